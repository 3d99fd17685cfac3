#include "planning_lock.h"

#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <chrono>

#include "uamp/planner/sampling.h"

namespace uamp::server {
namespace {

std::timed_mutex& Slot() {
  static std::timed_mutex slot;
  return slot;
}

}  // namespace

PlanningSlot::PlanningSlot(const std::atomic<bool>& cancel, std::uint32_t ompl_seed) {
  using namespace std::chrono_literals;
  while (!cancel.load()) {
    if (Slot().try_lock_for(10ms)) {
      acquired_ = true;
      break;
    }
  }
  if (!acquired_) return;
  // The planner seeds OMPL once per process (SeedOmplOnce, which also sets OMPL's log level).
  // Seeding again after random numbers were drawn is what makes the sequence restart; OMPL logs
  // an error about it ("will not lead to deterministic sampling"), which is wrong here because
  // no other plan draws meanwhile, so the log is silenced around the call.
  planner::SeedOmplOnce(ompl_seed);
  const ompl::msg::LogLevel level = ompl::msg::getLogLevel();
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  ompl::RNG::setSeed(ompl_seed == 0 ? 1 : ompl_seed);  // as SeedOmplOnce: OMPL rejects 0
  ompl::msg::setLogLevel(level);
}

PlanningSlot::~PlanningSlot() {
  if (acquired_) Slot().unlock();
}

}  // namespace uamp::server
