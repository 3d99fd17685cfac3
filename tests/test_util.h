#pragma once

// Shared test helpers: seeded random inputs and numerical comparisons that print both values, the
// difference and the tolerance.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "sanitizer_build.h"

namespace uamp::test {

/// True in a sanitizer build (ASan, TSan), where planning runs 35-50x slower than in the normal
/// build (bench/RESULTS.md, "Sanitizers").
inline constexpr bool kSanitizerBuild = UAMP_TEST_ASAN || UAMP_TEST_TSAN;

/// Root of the source tree (set by CTest; falls back to the compile-time path).
inline std::string SourceDir() {
  const char* dir = std::getenv("UAMP_SOURCE_DIR");
  return dir ? dir : UAMP_TEST_SOURCE_DIR;
}

/// The shared assets folder next to the repository (../shared/assets).
inline std::string SharedAssetsDir() {
  const char* dir = std::getenv("UAMP_SHARED_ASSETS_DIR");
  return dir ? dir : SourceDir() + "/../shared/assets";
}

/// The whole content of a file (empty when it cannot be read).
inline std::string ReadFile(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

/// Max-abs comparison of two matrices, with a message that shows both, the difference and tol.
template <typename A, typename B>
::testing::AssertionResult MatricesNear(const Eigen::MatrixBase<A>& actual,
                                        const Eigen::MatrixBase<B>& expected, double tolerance) {
  if (actual.rows() != expected.rows() || actual.cols() != expected.cols()) {
    return ::testing::AssertionFailure() << "size " << actual.rows() << "x" << actual.cols()
                                         << " vs " << expected.rows() << "x" << expected.cols();
  }
  const double difference = (actual - expected).cwiseAbs().maxCoeff();
  if (difference <= tolerance && std::isfinite(difference)) return ::testing::AssertionSuccess();
  std::ostringstream s;
  const Eigen::IOFormat format(Eigen::StreamPrecision, 0, ", ", "\n", "[", "]");
  s << "max |difference| " << difference << " > tolerance " << tolerance << "\nactual:\n"
    << actual.format(format) << "\nexpected:\n"
    << expected.format(format);
  return ::testing::AssertionFailure() << s.str();
}

/// Threads that keep the machine's cores busy while they live (for tests of results that must
/// not depend on the machine's load): by default two per core. Stopped and joined by the destructor.
class CpuLoad {
 public:
  explicit CpuLoad(int threads = 2 * static_cast<int>(std::max(1u, std::thread::hardware_concurrency()))) {
    for (int i = 0; i < threads; ++i) {
      threads_.emplace_back([this] {
        while (!stop_.load(std::memory_order_relaxed)) {
        }
      });
    }
  }
  ~CpuLoad() {
    stop_ = true;
    for (std::thread& t : threads_) t.join();
  }
  CpuLoad(const CpuLoad&) = delete;
  CpuLoad& operator=(const CpuLoad&) = delete;

 private:
  std::atomic<bool> stop_{false};
  std::vector<std::thread> threads_;
};

}  // namespace uamp::test
