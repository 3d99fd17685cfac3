// The symbolic layer's search (uamp/symbolic): a household problem (three containers behind a door,
// a drawer and an open bin, five objects, one in the way) and generated n-object rearrangements
// (objects moved between four tables and two closed containers), greedy h_FF and breadth-first.

#include <benchmark/benchmark.h>

#include <string>

#include "uamp/symbolic/domain.h"
#include "uamp/symbolic/strips.h"

namespace {

using uamp::symbolic::DomainSpec;
using uamp::symbolic::GoalFact;
using Kind = uamp::symbolic::GoalFact::Kind;

// The household task of examples/household_goal.json, in symbolic form.
std::pair<DomainSpec, std::vector<GoalFact>> Household() {
  DomainSpec d;
  d.objects = {"toy", "cup", "block", "ball"};
  d.places = {{"table", 0, "", ""},
              {"side_table", 0, "", ""},
              {"cabinet/shelf", 1, "cabinet/door_hinge", ""},
              {"chest/drawer", 0, "chest/drawer_slider", ""},
              {"bin/bin", 0, "", ""}};
  d.joints = {{"cabinet/door_hinge", {"closed", "open"}, 1},
              {"chest/drawer_slider", {"closed", "open"}, 1}};
  d.object_place = {
      {"toy", "table"}, {"cup", "cabinet/shelf"}, {"block", "side_table"}, {"ball", "table"}};
  d.joint_level = {{"cabinet/door_hinge", 0}, {"chest/drawer_slider", 0}};
  const std::vector<GoalFact> goal = {{Kind::kIn, "toy", "cabinet/shelf", 0},
                                      {Kind::kIn, "block", "chest/drawer", 0},
                                      {Kind::kIn, "ball", "bin/bin", 0},
                                      {Kind::kJoint, "cabinet/door_hinge", "", 0},
                                      {Kind::kJoint, "chest/drawer_slider", "", 0},
                                      {Kind::kHandEmpty, "", "", 0}};
  return {d, goal};
}

// n objects spread over four tables, each to go to the next table or into one of two closed
// containers, both closed again at the end.
std::pair<DomainSpec, std::vector<GoalFact>> Rearrangement(int n) {
  DomainSpec d;
  d.places = {{"t0", 0, "", ""}, {"t1", 0, "", ""},   {"t2", 0, "", ""},
              {"t3", 0, "", ""}, {"c0", 0, "j0", ""}, {"c1", 0, "j1", ""}};
  d.joints = {{"j0", {"closed", "open"}, 1}, {"j1", {"closed", "open"}, 1}};
  d.joint_level = {{"j0", 0}, {"j1", 0}};
  std::vector<GoalFact> goal;
  for (int i = 0; i < n; ++i) {
    const std::string o = "o" + std::to_string(i);
    d.objects.push_back(o);
    d.object_place[o] = "t" + std::to_string(i % 4);
    const std::string to =
        i % 3 == 0 ? "c" + std::to_string(i % 2) : "t" + std::to_string((i + 1) % 4);
    goal.push_back({Kind::kIn, o, to, 0});
  }
  goal.push_back({Kind::kJoint, "j0", "", 0});
  goal.push_back({Kind::kJoint, "j1", "", 0});
  goal.push_back({Kind::kHandEmpty, "", "", 0});
  return {d, goal};
}

void Run(benchmark::State& state, const std::pair<DomainSpec, std::vector<GoalFact>>& problem,
         uamp::symbolic::SearchMode mode) {
  std::size_t length = 0;
  std::int64_t expanded = 0;
  for (auto _ : state) {
    // Grounding is part of every goal task's planning: measured with the search.
    const uamp::symbolic::GroundedProblem g = uamp::symbolic::Ground(problem.first, problem.second);
    uamp::symbolic::SearchOptions options;
    options.mode = mode;
    const uamp::symbolic::SearchResult r = uamp::symbolic::Search(g.problem, options);
    if (r.status != uamp::symbolic::SearchStatus::kSolved) state.SkipWithError(r.message.c_str());
    length = r.plan.size();
    expanded = r.expanded;
  }
  state.counters["plan_length"] = static_cast<double>(length);
  state.counters["expanded"] = static_cast<double>(expanded);
}

void BM_HouseholdGreedy(benchmark::State& state) {
  Run(state, Household(), uamp::symbolic::SearchMode::kGreedy);
}
void BM_HouseholdBreadthFirst(benchmark::State& state) {
  Run(state, Household(), uamp::symbolic::SearchMode::kBreadthFirst);
}
void BM_RearrangementGreedy(benchmark::State& state) {
  Run(state, Rearrangement(static_cast<int>(state.range(0))), uamp::symbolic::SearchMode::kGreedy);
}

BENCHMARK(BM_HouseholdGreedy)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_HouseholdBreadthFirst)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RearrangementGreedy)->Arg(4)->Arg(8)->Arg(16)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
