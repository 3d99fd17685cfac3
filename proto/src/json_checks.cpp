#include "json_checks.h"

#include <cmath>
#include <cstdio>

#include "uamp/model/math.h"

namespace uamp::proto::detail {

namespace {

const char* TypeName(const Json& value) {
  switch (value.type()) {
    case Json::value_t::object:
      return "an object";
    case Json::value_t::array:
      return "an array";
    case Json::value_t::string:
      return "a string";
    case Json::value_t::boolean:
      return "a boolean";
    case Json::value_t::null:
      return "null";
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned:
    case Json::value_t::number_float:
      return "a number";
    default:
      return "a value";
  }
}

}  // namespace

std::string Quote(std::string_view text) { return "\"" + std::string(text) + "\""; }

std::string Describe(const Json& value) {
  switch (value.type()) {
    case Json::value_t::string: {
      std::string text = value.get<std::string>();
      if (text.size() > 40) text = text.substr(0, 37) + "...";
      return Quote(text);
    }
    case Json::value_t::boolean:
      return value.get<bool>() ? "true" : "false";
    case Json::value_t::null:
      return "null";
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned:
      return value.dump();
    case Json::value_t::number_float:
      return FormatNumber(value.get<double>());
    default:
      return TypeName(value);
  }
}

std::string FormatNumber(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.6g", value);
  return buffer;
}

std::string JoinNames(const std::vector<std::string>& names) {
  if (names.empty()) return "none";
  std::string joined;
  for (const std::string& name : names) {
    if (!joined.empty()) joined += ", ";
    joined += name;
  }
  return joined;
}

std::string JoinNames(std::span<const std::string_view> names) {
  return JoinNames(std::vector<std::string>(names.begin(), names.end()));
}

void Checker::Report(std::string pointer, std::string message) {
  problems_->push_back({std::move(pointer), std::move(message)});
}

bool Checker::Object(const Json& value, const std::string& pointer,
                     std::span<const std::string_view> keys, std::string_view what,
                     std::string_view key_context) {
  if (!value.is_object()) {
    Report(pointer, "expected " + std::string(what) + ", got " + Describe(value));
    return false;
  }
  for (const auto& [key, member] : value.items()) {
    bool known = false;
    for (const std::string_view k : keys) known = known || k == key;
    if (!known) {
      Report(PointerAppend(pointer, key), "unknown key " + Quote(key) + std::string(key_context) +
                                              " (valid keys: " + JoinNames(keys) + ")");
    }
  }
  return true;
}

const Json* Checker::Member(const Json& object, std::string_view key) {
  if (!object.is_object()) return nullptr;
  const auto it = object.find(std::string(key));
  return it == object.end() ? nullptr : &*it;
}

const Json* Checker::Required(const Json& object, const std::string& pointer, std::string_view key,
                              std::string_view hint) {
  const Json* member = Member(object, key);
  if (member == nullptr) {
    Report(PointerAppend(pointer, key), "missing required key " + Quote(key) + std::string(hint));
  }
  return member;
}

std::optional<std::string> Checker::String(const Json& value, const std::string& pointer) {
  if (!value.is_string()) {
    Report(pointer, "expected a string, got " + Describe(value));
    return std::nullopt;
  }
  std::string text = value.get<std::string>();
  if (text.empty()) {
    Report(pointer, "must not be empty");
    return std::nullopt;
  }
  return text;
}

std::optional<std::string> Checker::Enum(const Json& value, const std::string& pointer,
                                         std::span<const std::string_view> names,
                                         std::string_view what, std::string_view plural) {
  if (!value.is_string()) {
    Report(pointer, "expected " + std::string(what) + " name (a string), got " + Describe(value));
    return std::nullopt;
  }
  const std::string text = value.get<std::string>();
  for (const std::string_view name : names) {
    if (name == text) return text;
  }
  Report(pointer, "unknown " + std::string(what) + " " + Quote(text) + " (" + std::string(plural) +
                      ": " + JoinNames(names) + ")");
  return std::nullopt;
}

std::optional<double> Checker::Number(const Json& value, const std::string& pointer, Bound bound) {
  if (!value.is_number()) {
    Report(pointer, "expected a number, got " + Describe(value));
    return std::nullopt;
  }
  const double number = value.get<double>();
  if (!std::isfinite(number)) {
    Report(pointer, "must be a finite number");
    return std::nullopt;
  }
  if (bound == Bound::kPositive && !(number > 0.0)) {
    Report(pointer, "must be positive, got " + FormatNumber(number));
    return std::nullopt;
  }
  if (bound == Bound::kNonNegative && number < 0.0) {
    Report(pointer, "must be zero or positive, got " + FormatNumber(number));
    return std::nullopt;
  }
  return number;
}

std::optional<double> Checker::NumberIn(const Json& value, const std::string& pointer, double lower,
                                        double upper, std::string_view unit) {
  const std::optional<double> number = Number(value, pointer);
  if (!number) return std::nullopt;
  if (*number < lower || *number > upper) {
    Report(pointer, "must be between " + FormatNumber(lower) + std::string(unit) + " and " +
                        FormatNumber(upper) + std::string(unit) + ", got " + FormatNumber(*number));
    return std::nullopt;
  }
  return number;
}

std::optional<double> Checker::NumberAtMost(const Json& value, const std::string& pointer, Bound bound,
                                            double upper, std::string_view unit) {
  const std::optional<double> number = Number(value, pointer, bound);
  if (!number) return std::nullopt;
  if (*number > upper) {
    Report(pointer, "must be at most " + FormatNumber(upper) + std::string(unit) + ", got " +
                        FormatNumber(*number));
    return std::nullopt;
  }
  return number;
}

std::optional<Eigen::Vector3d> Checker::Vector3AtMost(const Json& value, const std::string& pointer,
                                                      Bound bound, double upper, std::string_view unit) {
  const std::optional<Eigen::Vector3d> v = Vector3(value, pointer, bound);
  if (!v) return std::nullopt;
  bool ok = true;
  for (int i = 0; i < 3; ++i) {
    if ((*v)(i) > upper) {
      Report(PointerAppend(pointer, static_cast<std::size_t>(i)),
             "must be at most " + FormatNumber(upper) + std::string(unit) + ", got " + FormatNumber((*v)(i)));
      ok = false;
    }
  }
  if (!ok) return std::nullopt;
  return v;
}

std::optional<Eigen::Vector3d> Checker::Vector3In(const Json& value, const std::string& pointer,
                                                  double lower, double upper,
                                                  std::string_view unit) {
  if (!value.is_array() || value.size() != 3) return Vector3(value, pointer);  // reports the shape
  Eigen::Vector3d vector;
  bool ok = true;
  for (std::size_t i = 0; i < 3; ++i) {
    const std::optional<double> number =
        NumberIn(value[i], PointerAppend(pointer, i), lower, upper, unit);
    ok = ok && number.has_value();
    if (number) vector[static_cast<Eigen::Index>(i)] = *number;
  }
  if (!ok) return std::nullopt;
  return vector;
}

std::optional<bool> Checker::Bool(const Json& value, const std::string& pointer) {
  if (!value.is_boolean()) {
    Report(pointer, "expected true or false, got " + Describe(value));
    return std::nullopt;
  }
  return value.get<bool>();
}

std::optional<std::int64_t> Checker::Integer(const Json& value, const std::string& pointer,
                                             std::int64_t lower, std::int64_t upper) {
  if (!value.is_number()) {
    Report(pointer, "expected an integer, got " + Describe(value));
    return std::nullopt;
  }
  if (value.is_number_unsigned()) {
    const std::uint64_t number = value.get<std::uint64_t>();
    if (number <= static_cast<std::uint64_t>(upper) && static_cast<std::int64_t>(number) >= lower) {
      return static_cast<std::int64_t>(number);
    }
  } else if (value.is_number_integer()) {
    const std::int64_t number = value.get<std::int64_t>();
    if (number >= lower && number <= upper) return number;
  } else {
    const double number = value.get<double>();
    if (std::floor(number) != number) {
      Report(pointer, "expected an integer, got " + FormatNumber(number));
      return std::nullopt;
    }
    if (number >= static_cast<double>(lower) && number <= static_cast<double>(upper)) {
      return static_cast<std::int64_t>(number);
    }
  }
  Report(pointer, "must be an integer between " + std::to_string(lower) + " and " +
                      std::to_string(upper) + ", got " + value.dump());
  return std::nullopt;
}

std::optional<Eigen::Vector3d> Checker::Vector3(const Json& value, const std::string& pointer,
                                                Bound bound) {
  if (!value.is_array() || value.size() != 3) {
    Report(pointer, "expected an array of 3 numbers, got " +
                        (value.is_array() ? "an array of " + std::to_string(value.size()) +
                                                (value.size() == 1 ? " element" : " elements")
                                          : Describe(value)));
    return std::nullopt;
  }
  Eigen::Vector3d vector;
  bool ok = true;
  for (std::size_t i = 0; i < 3; ++i) {
    const std::optional<double> number = Number(value[i], PointerAppend(pointer, i), bound);
    ok = ok && number.has_value();
    if (number) vector[static_cast<Eigen::Index>(i)] = *number;
  }
  if (!ok) return std::nullopt;
  return vector;
}

std::optional<Eigen::Isometry3d> Checker::Pose(const Json& value, const std::string& pointer) {
  static constexpr std::string_view kKeys[] = {"xyz", "rpy", "quat"};
  if (!Object(value, pointer, kKeys,
              R"(a pose object ({"xyz": [x, y, z], "rpy": [roll, pitch, yaw]} or "quat": [x, y, z, w]))")) {
    return std::nullopt;
  }
  const std::size_t before = problem_count();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  if (const Json* xyz = Member(value, "xyz")) {
    if (const auto p = Vector3(*xyz, PointerAppend(pointer, "xyz"))) X.translation() = *p;
  }
  const Json* rpy = Member(value, "rpy");
  const Json* quat = Member(value, "quat");
  if (rpy != nullptr && quat != nullptr) {
    Report(pointer, R"(give the orientation either as "rpy" or as "quat", not both)");
  }
  if (rpy != nullptr) {
    if (const auto angles = Vector3(*rpy, PointerAppend(pointer, "rpy"))) {
      X.linear() = planner::RotationFromRpy(*angles);
    }
  }
  if (quat != nullptr) {
    const std::string quat_pointer = PointerAppend(pointer, "quat");
    if (!quat->is_array() || quat->size() != 4) {
      Report(quat_pointer,
             "expected an array of 4 numbers [x, y, z, w], got " +
                 (quat->is_array() ? "an array of " + std::to_string(quat->size()) +
                                         (quat->size() == 1 ? " element" : " elements")
                                   : Describe(*quat)));
    } else {
      Eigen::Vector4d xyzw;
      bool ok = true;
      for (std::size_t i = 0; i < 4; ++i) {
        const auto number = Number((*quat)[i], PointerAppend(quat_pointer, i));
        ok = ok && number.has_value();
        if (number) xyzw[static_cast<Eigen::Index>(i)] = *number;
      }
      if (ok) {
        const double norm = xyzw.norm();
        if (!(norm > 1e-9) || !std::isfinite(norm)) {
          Report(quat_pointer, "the quaternion is zero; give a unit quaternion [x, y, z, w] "
                               "(the identity is [0, 0, 0, 1])");
        } else {
          const Eigen::Quaterniond q(xyzw[3] / norm, xyzw[0] / norm, xyzw[1] / norm, xyzw[2] / norm);
          X.linear() = q.toRotationMatrix();
        }
      }
    }
  }
  if (problem_count() != before) return std::nullopt;
  return X;
}

std::optional<std::vector<std::pair<std::string, double>>> Checker::NumberMap(
    const Json& value, const std::string& pointer) {
  if (!value.is_object()) {
    Report(pointer, R"(expected an object of joint values ({"joint_name": value, ...}), got )" +
                        Describe(value));
    return std::nullopt;
  }
  std::vector<std::pair<std::string, double>> entries;
  bool ok = true;
  for (const auto& [key, member] : value.items()) {
    const auto number = Number(member, PointerAppend(pointer, key));
    ok = ok && number.has_value();
    if (number) entries.emplace_back(key, *number);
  }
  if (!ok) return std::nullopt;
  return entries;
}

}  // namespace uamp::proto::detail
