#pragma once

// A small JSON Schema (draft 2020-12) validator for the tests: the subset of keywords our schemas use.
// A keyword it does not know is an error (so a schema cannot silently rely on an unchecked keyword).

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace uamp::test {

class JsonSchema {
 public:
  /// Throws std::invalid_argument when the schema uses a keyword outside the supported subset.
  explicit JsonSchema(nlohmann::ordered_json schema);
  /// The schema in the file at `path` (std::invalid_argument when it cannot be read or parsed).
  static JsonSchema FromFile(const std::string& path);

  /// The violations of `instance`, each "pointer: what" (empty when valid).
  std::vector<std::string> Validate(const nlohmann::ordered_json& instance) const;

 private:
  void CheckKeywords(const nlohmann::ordered_json& schema, const std::string& where) const;
  void Validate(const nlohmann::ordered_json& schema, const nlohmann::ordered_json& instance,
                const std::string& pointer, std::vector<std::string>* errors) const;
  const nlohmann::ordered_json& Resolve(const std::string& ref) const;

  nlohmann::ordered_json root_;
};

}  // namespace uamp::test
