#pragma once

// Shared by the fuzzers: where the bundled models are, and a check that reports a broken property
// as a crash (libFuzzer keeps the input; the replay test fails on it).

#include <cstdio>
#include <cstdlib>
#include <string>

namespace uamp::fuzz {

/// Root of the source tree (the replay test gets it from CTest; the fuzzers use the build's path).
inline std::string SourceDir() {
  const char* dir = std::getenv("UAMP_SOURCE_DIR");
  return dir ? dir : UAMP_TEST_SOURCE_DIR;
}

/// Aborts with `what` when `ok` is false: a property every input must keep.
inline void Require(bool ok, const std::string& what) {
  if (ok) return;
  std::fprintf(stderr, "fuzz property broken: %s\n", what.c_str());
  std::abort();
}

}  // namespace uamp::fuzz
