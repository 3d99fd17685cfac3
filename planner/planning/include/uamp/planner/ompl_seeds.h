#pragma once

// Reproducible OMPL random numbers for plans running in parallel threads.
//
// Every ompl::RNG takes its seed, when constructed, from one process-global seed generator; that is
// why the planner seeds OMPL once per process (uamp/planner/sampling.h, SeedOmplOnce) and why two plans
// running at once in one process would draw each other's seeds. While a ThreadOmplSeeds lives on a
// thread, the ompl::RNG instances constructed on that thread take their seeds from a stream of its
// own instead: the same sequence OMPL's global generator yields after ompl::RNG::setSeed(seed)
// (std::ranlux24_base, uniform in 1 … 10^9, checked against OMPL 1.5.2 by tests/planner/ompl_seeds_test.cpp). So a
// plan made on a worker thread draws exactly the numbers `uamp plan` draws in a fresh process,
// whatever the other workers do. Other threads keep OMPL's own behaviour.
//
// Mechanism: this library defines ompl::RNG::RNG() (planner/planning/src/ompl_seeds.cpp). An executable
// linking it uses that definition for libompl's calls too (ELF symbol interposition: libompl calls
// its constructor through the PLT); without a stream on the calling thread the definition forwards
// to libompl's own constructor.

#include <cstdint>

namespace uamp::planner {

class ThreadOmplSeeds {
 public:
  /// Starts the calling thread's stream as OMPL's generator starts after setSeed(seed) (0 as 1,
  /// as the planner does). Not nestable.
  explicit ThreadOmplSeeds(std::uint32_t seed);
  /// Back to OMPL's global generator for this thread.
  ~ThreadOmplSeeds();
  ThreadOmplSeeds(const ThreadOmplSeeds&) = delete;
  ThreadOmplSeeds& operator=(const ThreadOmplSeeds&) = delete;

  /// Seeds drawn from this thread's stream so far (for tests: proves the interposition works).
  static std::uint64_t drawn();
};

}  // namespace uamp::planner
