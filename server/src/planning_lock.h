#pragma once

// Planning is serialised in the server: OMPL's random numbers come from one process-global seed
// generator (planner/sampling.h), so a plan is reproducible only when it starts from a generator
// freshly seeded with its task's seed and no other plan draws from it while it runs.

#include <atomic>
#include <cstdint>
#include <mutex>

namespace uamp::server {

/// Holds the process's planning slot for its lifetime. The constructor waits for the slot, giving
/// up when `cancel` becomes true (then acquired() is false); once acquired it reseeds OMPL's seed
/// generator with `ompl_seed`, so that the plan that follows draws the same random numbers as in a
/// fresh `uamp plan` process.
class PlanningSlot {
 public:
  PlanningSlot(const std::atomic<bool>& cancel, std::uint32_t ompl_seed);
  ~PlanningSlot();
  PlanningSlot(const PlanningSlot&) = delete;
  PlanningSlot& operator=(const PlanningSlot&) = delete;
  bool acquired() const { return acquired_; }

 private:
  bool acquired_ = false;
};

}  // namespace uamp::server
