#pragma once

// Counts heap allocations in a test executable, to prove that a real-time path (trajectory
// evaluation, a control step) does not allocate. Add tests/allocation_counter.cpp to the
// executable's SOURCES: it replaces the global operator new (every form) and, in builds without
// a sanitizer, glibc's malloc family too (Eigen allocates with std::malloc, not operator new).

#include <cstdint>

namespace uamp::test {

/// Allocations (operator new, malloc, calloc, realloc, aligned forms) so far in this process.
std::int64_t AllocationCount();

/// True when malloc itself is counted (not in ASan/TSan builds, where the sanitizer owns it).
bool CountsMalloc();

/// Counts the allocations made while it is alive: `AllocationCounter c; f(); c.count()`.
class AllocationCounter {
 public:
  AllocationCounter() : start_(AllocationCount()) {}
  std::int64_t count() const { return AllocationCount() - start_; }

 private:
  std::int64_t start_;
};

}  // namespace uamp::test
