#include "json_schema.h"

#include <cmath>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>

namespace uamp::test {
namespace {

using Json = nlohmann::ordered_json;

const std::set<std::string> kAnnotations = {"$schema", "$id", "$comment", "title", "description",
                                            "default", "examples", "$defs"};
const std::set<std::string> kKeywords = {
    "type",    "enum",     "const",   "properties", "required",         "additionalProperties",
    "items",   "minItems", "maxItems", "minimum",   "maximum",          "exclusiveMinimum",
    "exclusiveMaximum", "minLength", "pattern", "oneOf", "anyOf", "allOf", "not", "$ref"};

bool HasType(const Json& instance, const std::string& type) {
  if (type == "object") return instance.is_object();
  if (type == "array") return instance.is_array();
  if (type == "string") return instance.is_string();
  if (type == "boolean") return instance.is_boolean();
  if (type == "null") return instance.is_null();
  if (type == "number") return instance.is_number();
  if (type == "integer") {
    if (instance.is_number_integer() || instance.is_number_unsigned()) return true;
    return instance.is_number_float() && std::floor(instance.get<double>()) == instance.get<double>();
  }
  throw std::invalid_argument("unknown type " + type);
}

// JSON Schema equality: numbers compare by value (1 == 1.0).
bool Equal(const Json& a, const Json& b) {
  if (a.is_number() && b.is_number()) return a.get<double>() == b.get<double>();
  if (a.type() != b.type()) return false;
  if (a.is_array()) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (!Equal(a[i], b[i])) return false;
    }
    return true;
  }
  if (a.is_object()) {
    if (a.size() != b.size()) return false;
    for (const auto& [key, value] : a.items()) {
      if (!b.contains(key) || !Equal(value, b.at(key))) return false;
    }
    return true;
  }
  return a == b;
}

std::string Append(const std::string& pointer, const std::string& key) { return pointer + "/" + key; }

// Code points, not bytes, as minLength counts.
std::size_t Utf8Length(const std::string& text) {
  std::size_t length = 0;
  for (const unsigned char c : text) length += (c & 0xC0) != 0x80;
  return length;
}

}  // namespace

JsonSchema::JsonSchema(Json schema) : root_(std::move(schema)) { CheckKeywords(root_, "#"); }

JsonSchema JsonSchema::FromFile(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw std::invalid_argument("cannot read the schema " + path);
  std::ostringstream text;
  text << file.rdbuf();
  try {
    return JsonSchema(Json::parse(text.str()));
  } catch (const Json::exception& e) {
    throw std::invalid_argument("the schema " + path + " is not JSON: " + e.what());
  }
}

void JsonSchema::CheckKeywords(const Json& schema, const std::string& where) const {
  if (schema.is_boolean()) return;
  if (!schema.is_object()) throw std::invalid_argument(where + ": a schema must be an object or a boolean");
  for (const auto& [key, value] : schema.items()) {
    if (kAnnotations.count(key) == 0 && kKeywords.count(key) == 0) {
      throw std::invalid_argument(where + ": unsupported keyword " + key);
    }
  }
  if (schema.contains("$defs")) {
    for (const auto& [key, value] : schema["$defs"].items()) CheckKeywords(value, where + "/$defs/" + key);
  }
  if (schema.contains("properties")) {
    for (const auto& [key, value] : schema["properties"].items()) {
      CheckKeywords(value, where + "/properties/" + key);
    }
  }
  for (const char* key : {"items", "additionalProperties", "not"}) {
    if (schema.contains(key)) CheckKeywords(schema[key], where + "/" + key);
  }
  for (const char* key : {"oneOf", "anyOf", "allOf"}) {
    if (!schema.contains(key)) continue;
    for (std::size_t i = 0; i < schema[key].size(); ++i) {
      CheckKeywords(schema[key][i], where + "/" + key + "/" + std::to_string(i));
    }
  }
  if (schema.contains("$ref")) Resolve(schema["$ref"].get<std::string>());
}

const Json& JsonSchema::Resolve(const std::string& ref) const {
  if (!ref.starts_with("#/")) throw std::invalid_argument("only local $ref are supported: " + ref);
  return root_.at(Json::json_pointer(ref.substr(1)));
}

std::vector<std::string> JsonSchema::Validate(const Json& instance) const {
  std::vector<std::string> errors;
  Validate(root_, instance, "", &errors);
  return errors;
}

void JsonSchema::Validate(const Json& schema, const Json& instance, const std::string& pointer,
                          std::vector<std::string>* errors) const {
  auto fail = [&](const std::string& what) { errors->push_back(pointer + ": " + what); };
  if (schema.is_boolean()) {
    if (!schema.get<bool>()) fail("no value is allowed here");
    return;
  }
  if (schema.contains("$ref")) Validate(Resolve(schema["$ref"].get<std::string>()), instance, pointer, errors);
  if (schema.contains("type")) {
    const Json& type = schema["type"];
    bool ok = false;
    if (type.is_array()) {
      for (const Json& t : type) ok = ok || HasType(instance, t.get<std::string>());
    } else {
      ok = HasType(instance, type.get<std::string>());
    }
    if (!ok) fail("type is not " + type.dump());
  }
  if (schema.contains("enum")) {
    bool ok = false;
    for (const Json& value : schema["enum"]) ok = ok || Equal(value, instance);
    if (!ok) fail("not one of " + schema["enum"].dump());
  }
  if (schema.contains("const") && !Equal(schema["const"], instance)) fail("not " + schema["const"].dump());
  if (instance.is_number()) {
    const double x = instance.get<double>();
    if (schema.contains("minimum") && x < schema["minimum"].get<double>()) fail("below minimum");
    if (schema.contains("maximum") && x > schema["maximum"].get<double>()) fail("above maximum");
    if (schema.contains("exclusiveMinimum") && x <= schema["exclusiveMinimum"].get<double>()) {
      fail("not above exclusiveMinimum");
    }
    if (schema.contains("exclusiveMaximum") && x >= schema["exclusiveMaximum"].get<double>()) {
      fail("not below exclusiveMaximum");
    }
  }
  if (instance.is_string()) {
    const std::string text = instance.get<std::string>();
    if (schema.contains("minLength") && Utf8Length(text) < schema["minLength"].get<std::size_t>()) {
      fail("shorter than minLength");
    }
    if (schema.contains("pattern") &&
        !std::regex_search(text, std::regex(schema["pattern"].get<std::string>(), std::regex::ECMAScript))) {
      fail("does not match " + schema["pattern"].get<std::string>());
    }
  }
  if (instance.is_array()) {
    if (schema.contains("minItems") && instance.size() < schema["minItems"].get<std::size_t>()) {
      fail("fewer than minItems");
    }
    if (schema.contains("maxItems") && instance.size() > schema["maxItems"].get<std::size_t>()) {
      fail("more than maxItems");
    }
    if (schema.contains("items")) {
      for (std::size_t i = 0; i < instance.size(); ++i) {
        Validate(schema["items"], instance[i], Append(pointer, std::to_string(i)), errors);
      }
    }
  }
  if (instance.is_object()) {
    if (schema.contains("required")) {
      for (const Json& key : schema["required"]) {
        if (!instance.contains(key.get<std::string>())) fail("missing " + key.get<std::string>());
      }
    }
    const Json* properties = schema.contains("properties") ? &schema["properties"] : nullptr;
    for (const auto& [key, value] : instance.items()) {
      if (properties != nullptr && properties->contains(key)) {
        Validate((*properties)[key], value, Append(pointer, key), errors);
      } else if (schema.contains("additionalProperties")) {
        Validate(schema["additionalProperties"], value, Append(pointer, key), errors);
      }
    }
  }
  auto count_valid = [&](const Json& list) {
    int valid = 0;
    for (const Json& sub : list) {
      std::vector<std::string> sub_errors;
      Validate(sub, instance, pointer, &sub_errors);
      valid += sub_errors.empty();
    }
    return valid;
  };
  if (schema.contains("allOf")) {
    for (const Json& sub : schema["allOf"]) Validate(sub, instance, pointer, errors);
  }
  if (schema.contains("anyOf") && count_valid(schema["anyOf"]) == 0) fail("matches none of anyOf");
  if (schema.contains("oneOf")) {
    const int valid = count_valid(schema["oneOf"]);
    if (valid != 1) fail("matches " + std::to_string(valid) + " of oneOf, not exactly one");
  }
  if (schema.contains("not")) {
    std::vector<std::string> sub_errors;
    Validate(schema["not"], instance, pointer, &sub_errors);
    if (sub_errors.empty()) fail("matches the schema under \"not\"");
  }
}

}  // namespace uamp::test
