#pragma once

/// @file
/// Invariant checks. A broken invariant is a bug in uamp, never a user error: it prints where and why,
/// then aborts. Bad input is reported by exceptions or problem lists at the module boundary instead.

#include <cstdio>
#include <cstdlib>

namespace uamp::detail {
[[noreturn]] inline void DemandFailed(const char* condition, const char* message, const char* file,
                                      int line) {
  std::fprintf(stderr, "uamp: invariant violated at %s:%d: %s (%s)\n", file, line, message,
               condition);
  std::abort();
}
}  // namespace uamp::detail

/// Aborts with a message when `condition` is false. Active in every build type.
#define UAMP_DEMAND(condition, message)                                   \
  do {                                                                    \
    if (!(condition)) {                                                   \
      ::uamp::detail::DemandFailed(#condition, message, __FILE__, __LINE__); \
    }                                                                     \
  } while (false)
