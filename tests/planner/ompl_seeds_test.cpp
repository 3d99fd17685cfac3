// ThreadOmplSeeds: with a stream on a thread, ompl::RNG instances built there get the seeds OMPL's
// own global generator gives after ompl::RNG::setSeed (the same numbers `uamp plan` draws in a fresh
// process), independently of other threads; without one, OMPL's global generator as before.

#include <gtest/gtest.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <thread>
#include <vector>

#include "uamp/planner/ompl_seeds.h"

namespace uamp::planner {
namespace {

// The first `n` seeds OMPL's global generator hands out after setSeed(seed) (this thread, no stream).
std::vector<std::uint_fast32_t> GlobalSeeds(std::uint32_t seed, int n) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);  // "changing the seed now ..." is what is meant here
  ompl::RNG::setSeed(seed);
  std::vector<std::uint_fast32_t> seeds;
  for (int i = 0; i < n; ++i) seeds.push_back(ompl::RNG().getLocalSeed());
  return seeds;
}

std::vector<std::uint_fast32_t> StreamSeeds(std::uint32_t seed, int n) {
  ThreadOmplSeeds stream(seed);
  std::vector<std::uint_fast32_t> seeds;
  for (int i = 0; i < n; ++i) seeds.push_back(ompl::RNG().getLocalSeed());
  return seeds;
}

TEST(ThreadOmplSeeds, StreamEqualsOmplsGlobalGeneratorAfterSetSeed) {
  for (const std::uint32_t seed : {1u, 2u, 3u, 17u, 1000u, 123456789u, 4294967295u}) {
    const std::vector<std::uint_fast32_t> global = GlobalSeeds(seed, 200);
    const std::uint64_t before = ThreadOmplSeeds::drawn();
    EXPECT_EQ(StreamSeeds(seed, 200), global) << "seed " << seed;
    EXPECT_EQ(ThreadOmplSeeds::drawn() - before, 200u);  // they came from the stream
  }
  // Seed 0 is used as 1, as the planner does for OMPL.
  EXPECT_EQ(StreamSeeds(0, 20), GlobalSeeds(1, 20));
  // Different seeds, different streams.
  EXPECT_NE(StreamSeeds(5, 5), StreamSeeds(6, 5));
}

TEST(ThreadOmplSeeds, StreamsOfConcurrentThreadsAreIndependent) {
  const std::vector<std::uint_fast32_t> expected_a = GlobalSeeds(11, 5000);
  const std::vector<std::uint_fast32_t> expected_b = GlobalSeeds(12, 5000);
  std::vector<std::uint_fast32_t> a;
  std::vector<std::uint_fast32_t> b;
  std::thread ta([&] { a = StreamSeeds(11, 5000); });
  std::thread tb([&] { b = StreamSeeds(12, 5000); });
  // Meanwhile this thread draws from OMPL's global generator.
  for (int i = 0; i < 5000; ++i) ompl::RNG().getLocalSeed();
  ta.join();
  tb.join();
  EXPECT_EQ(a, expected_a);
  EXPECT_EQ(b, expected_b);
}

TEST(ThreadOmplSeeds, WithoutAStreamOmplsGlobalGeneratorAdvances) {
  const std::vector<std::uint_fast32_t> expected = GlobalSeeds(21, 6);
  ompl::RNG::setSeed(21);  // (log silenced by GlobalSeeds)
  std::vector<std::uint_fast32_t> seeds;
  for (int i = 0; i < 3; ++i) seeds.push_back(ompl::RNG().getLocalSeed());
  { ThreadOmplSeeds stream(99); ompl::RNG().getLocalSeed(); }  // does not touch the global one
  for (int i = 0; i < 3; ++i) seeds.push_back(ompl::RNG().getLocalSeed());
  EXPECT_EQ(seeds, expected);
  // An instance with a local seed is unaffected.
  EXPECT_EQ(ompl::RNG(12345).getLocalSeed(), 12345u);
}

}  // namespace
}  // namespace uamp::planner
