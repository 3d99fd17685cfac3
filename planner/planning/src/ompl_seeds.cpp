#include "uamp/planner/ompl_seeds.h"

#include <dlfcn.h>
#include <ompl/util/RandomNumbers.h>

#include <new>
#include <random>

namespace uamp::planner {
namespace {

// OMPL 1.5.2's seed generator: std::ranlux24_base with std::uniform_int_distribution<>(1, 1e9).
struct SeedStream {
  bool active = false;
  std::ranlux24_base generator;
  std::uniform_int_distribution<> distribution{1, 1000000000};
  std::uint64_t drawn = 0;
};

thread_local SeedStream t_stream;

using Constructor = void (*)(void*);

// libompl's own ompl::RNG::RNG() (the next definition after ours in the lookup order).
Constructor OmplConstructor() {
  static const Constructor original =
      reinterpret_cast<Constructor>(dlsym(RTLD_NEXT, "_ZN4ompl3RNGC1Ev"));
  return original;
}

std::uint_fast32_t NextSeed() {
  if (t_stream.active) {
    ++t_stream.drawn;
    return static_cast<std::uint_fast32_t>(t_stream.distribution(t_stream.generator));
  }
  // A seed from OMPL's global generator, exactly as libompl's constructor draws it.
  const Constructor original = OmplConstructor();
  if (original == nullptr) return std::random_device{}() % 1000000000u + 1u;
  alignas(ompl::RNG) unsigned char storage[sizeof(ompl::RNG)];
  original(storage);
  ompl::RNG* rng = std::launder(reinterpret_cast<ompl::RNG*>(storage));
  const std::uint_fast32_t seed = rng->getLocalSeed();
  rng->~RNG();
  return seed;
}

}  // namespace

ThreadOmplSeeds::ThreadOmplSeeds(std::uint32_t seed) {
  t_stream.generator.seed(seed == 0 ? 1 : seed);
  t_stream.distribution.reset();
  t_stream.active = true;
}

ThreadOmplSeeds::~ThreadOmplSeeds() { t_stream.active = false; }

std::uint64_t ThreadOmplSeeds::drawn() { return t_stream.drawn; }

}  // namespace uamp::planner

// The interposed constructor (see ompl_seeds.h): an RNG seeded from the calling thread's stream
// when it has one, else from OMPL's global generator.
ompl::RNG::RNG() : RNG(uamp::planner::NextSeed()) {}
