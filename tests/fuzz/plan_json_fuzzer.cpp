// Fuzzes the plan document reader (`uamp simulate PLAN.json`, the server's `simulate`): it throws
// std::invalid_argument with "pointer: message" for anything malformed and nothing else; a plan it
// accepts is written again without throwing.

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "fuzz_util.h"
#include "uamp/proto/plan.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  uamp::planner::PlanResult plan;
  try {
    plan = uamp::proto::PlanFromJson(text);
  } catch (const std::invalid_argument& e) {
    uamp::fuzz::Require(std::string(e.what()).find(": ") != std::string::npos,
                        "the message names a pointer: " + std::string(e.what()));
    return 0;
  }
  const std::string again = uamp::proto::PlanToJson(plan, "fuzz");
  uamp::fuzz::Require(!again.empty(), "an accepted plan is written again");
  return 0;
}
