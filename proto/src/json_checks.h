#pragma once

// Reading JSON values with checks that report problems (JSON Pointer + message) instead of throwing.
// Private to proto: the public headers never include nlohmann.

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "json_value.h"
#include "uamp/proto/problem.h"

namespace uamp::proto::detail {

/// A short rendering of a value for messages: "abc" (quoted, shortened), 3, true, null, an object, an array.
std::string Describe(const Json& value);
/// A number as a user would write it: 1.57, 0.0175, 3, 1e-05.
std::string FormatNumber(double value);
/// "a, b, c"; "none" when empty.
std::string JoinNames(const std::vector<std::string>& names);
std::string JoinNames(std::span<const std::string_view> names);
/// The text in double quotes.
std::string Quote(std::string_view text);

enum class Bound { kAny, kPositive, kNonNegative };

class Checker {
 public:
  explicit Checker(std::vector<Problem>* problems) : problems_(problems) {}

  void Report(std::string pointer, std::string message);
  std::size_t problem_count() const { return problems_->size(); }

  /// Is `value` an object whose keys are all in `keys`? Reports a non-object (as `what`, e.g.
  /// "a pose object") and every unknown key (`key_context`, e.g. ` for action "pick"`, goes after the
  /// key in the message). Returns false only when `value` is not an object.
  bool Object(const Json& value, const std::string& pointer, std::span<const std::string_view> keys,
              std::string_view what = "an object", std::string_view key_context = "");
  /// Member `key` of an object, or null.
  static const Json* Member(const Json& object, std::string_view key);
  /// Member `key` of an object; reports it missing (with `hint` appended to the message) when absent.
  const Json* Required(const Json& object, const std::string& pointer, std::string_view key,
                       std::string_view hint = "");

  std::optional<std::string> String(const Json& value, const std::string& pointer);
  /// A string equal to one of `names` (`what` names the kind, e.g. "sampler"; the message lists the
  /// valid ones under `plural`, e.g. "samplers").
  std::optional<std::string> Enum(const Json& value, const std::string& pointer,
                                  std::span<const std::string_view> names, std::string_view what,
                                  std::string_view plural);
  std::optional<double> Number(const Json& value, const std::string& pointer, Bound bound = Bound::kAny);
  /// A number in [lower, upper] (`unit` is appended to the bounds in the message, e.g. " s").
  std::optional<double> NumberIn(const Json& value, const std::string& pointer, double lower,
                                 double upper, std::string_view unit = "");
  /// Number(value, pointer, bound) that is also at most `upper`.
  std::optional<double> NumberAtMost(const Json& value, const std::string& pointer, Bound bound,
                                     double upper, std::string_view unit = "");
  /// Vector3(value, pointer, bound) whose every component is at most `upper` (reported per component).
  std::optional<Eigen::Vector3d> Vector3AtMost(const Json& value, const std::string& pointer, Bound bound,
                                               double upper, std::string_view unit = "");
  /// An array of three numbers, each in [lower, upper] (reported per component).
  std::optional<Eigen::Vector3d> Vector3In(const Json& value, const std::string& pointer,
                                           double lower, double upper, std::string_view unit = "");
  std::optional<bool> Bool(const Json& value, const std::string& pointer);
  /// An integer (a number with an integral value) in [lower, upper].
  std::optional<std::int64_t> Integer(const Json& value, const std::string& pointer,
                                      std::int64_t lower, std::int64_t upper);
  /// An array of exactly three numbers, each within `bound`.
  std::optional<Eigen::Vector3d> Vector3(const Json& value, const std::string& pointer,
                                         Bound bound = Bound::kAny);
  /// {"xyz": [3], "rpy": [3]} or {"xyz": [3], "quat": [x, y, z, w]}; a missing part is zero/identity; the
  /// quaternion is normalised (a zero quaternion is an error).
  std::optional<Eigen::Isometry3d> Pose(const Json& value, const std::string& pointer);
  /// An object of name → number (e.g. joint values).
  std::optional<std::vector<std::pair<std::string, double>>> NumberMap(const Json& value,
                                                                       const std::string& pointer);

 private:
  std::vector<Problem>* problems_;
};

}  // namespace uamp::proto::detail
