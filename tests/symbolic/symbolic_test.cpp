// The symbolic planner: greedy plans replay fact by fact, breadth-first plans are shortest
// (against an independent iterative-deepening search on tiny problems), unreachable goals end
// with a message naming the unmet facts, and the domain's rules hold (a closed container's inside
// is unreachable, a joint moves only while its handle is held, one thing held at a time, a full
// container is emptied first).

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

#include "uamp/symbolic/domain.h"
#include "uamp/symbolic/strips.h"

namespace uamp::symbolic {
namespace {

using Kind = GoalFact::Kind;

// The cabinet task: toy on the table; goal: toy inside the shelf, door closed.
DomainSpec Cabinet() {
  DomainSpec d;
  d.objects = {"toy"};
  d.places = {{"table", 0, "", ""}, {"cabinet/shelf", 0, "cabinet/door_hinge", ""}};
  d.joints = {{"cabinet/door_hinge", {"closed", "open"}, 1}};
  d.object_place = {{"toy", "table"}};
  d.joint_level = {{"cabinet/door_hinge", 0}};
  return d;
}

std::vector<std::string> Names(const GroundedProblem& g, const std::vector<int>& plan) {
  std::vector<std::string> names;
  for (int a : plan) names.push_back(g.problem.actions[a].name);
  return names;
}

TEST(Symbolic, CabinetPlanIsTheEightStepSequence) {
  const std::vector<GoalFact> goal = {{Kind::kIn, "toy", "cabinet/shelf", 0},
                                      {Kind::kJoint, "cabinet/door_hinge", "", 0},
                                      {Kind::kHandEmpty, "", "", 0}};
  const GroundedProblem g = Ground(Cabinet(), goal);
  for (SearchMode mode : {SearchMode::kGreedy, SearchMode::kBreadthFirst}) {
    SearchOptions options;
    options.mode = mode;
    const SearchResult r = Search(g.problem, options);
    ASSERT_EQ(r.status, SearchStatus::kSolved) << r.message;
    const std::vector<std::string> expected = {"grasp(cabinet/door_hinge)",
                                               "move_joint(cabinet/door_hinge, closed, open)",
                                               "release(cabinet/door_hinge)",
                                               "pick(toy, table)",
                                               "place(toy, cabinet/shelf)",
                                               "grasp(cabinet/door_hinge)",
                                               "move_joint(cabinet/door_hinge, open, closed)",
                                               "release(cabinet/door_hinge)"};
    EXPECT_EQ(Names(g, r.plan), expected);
    std::string why;
    EXPECT_TRUE(Replay(g.problem, r.plan, &why)) << why;
  }
}

TEST(Symbolic, ClosedContainerIsUnreachableWithoutItsJointMoving) {
  DomainSpec d = Cabinet();
  d.joints[0].open_level = -1;  // the door never opens
  const GroundedProblem g = Ground(d, {{Kind::kIn, "toy", "cabinet/shelf", 0}});
  const SearchResult r = Search(g.problem);
  EXPECT_EQ(r.status, SearchStatus::kUnreachable);
  ASSERT_EQ(r.unmet.size(), 1U);
  EXPECT_EQ(g.problem.facts[r.unmet[0]], "in(toy, cabinet/shelf)");
  EXPECT_NE(r.message.find("in(toy, cabinet/shelf)"), std::string::npos) << r.message;
}

TEST(Symbolic, FullContainerIsEmptiedFirst) {
  // The drawer holds one thing and the cup is in it: the cup is moved out of the way.
  DomainSpec d;
  d.objects = {"toy", "cup"};
  d.places = {{"table", 0, "", ""}, {"chest/drawer", 1, "chest/slider", ""}};
  d.joints = {{"chest/slider", {"closed", "open"}, 1}};
  d.object_place = {{"toy", "table"}, {"cup", "chest/drawer"}};
  d.joint_level = {{"chest/slider", 0}};
  const GroundedProblem g = Ground(d, {{Kind::kIn, "toy", "chest/drawer", 0}});
  SearchOptions bfs;
  bfs.mode = SearchMode::kBreadthFirst;
  const SearchResult r = Search(g.problem, bfs);
  ASSERT_EQ(r.status, SearchStatus::kSolved) << r.message;
  const std::vector<std::string> names = Names(g, r.plan);
  // grasp, open, release, pick cup, place cup on the table, pick toy, place toy.
  ASSERT_EQ(names.size(), 7U);
  EXPECT_EQ(names[3], "pick(cup, chest/drawer)[1]");
  EXPECT_EQ(names[4], "place(cup, table)");
  // Two things in a one-place drawer: unreachable, named.
  const GroundedProblem both =
      Ground(d, {{Kind::kIn, "toy", "chest/drawer", 0}, {Kind::kIn, "cup", "chest/drawer", 0}});
  const SearchResult none = Search(both.problem, bfs);
  EXPECT_EQ(none.status, SearchStatus::kUnreachable);
  EXPECT_FALSE(none.unmet.empty());
  EXPECT_NE(none.message.find("unreachable goal"), std::string::npos) << none.message;
  const SearchResult none_greedy = Search(both.problem);
  EXPECT_EQ(none_greedy.status, SearchStatus::kUnreachable) << none_greedy.message;
}

TEST(Symbolic, OneThingHeldAndJointsMoveOnlyThroughTheirHandle) {
  const GroundedProblem g = Ground(Cabinet(), {{Kind::kHeld, "toy", "", 0}});
  // move_joint without holding, and pick while holding the handle, do not apply.
  std::vector<int> bad;
  for (std::size_t a = 0; a < g.problem.actions.size(); ++a) {
    if (g.problem.actions[a].name == "move_joint(cabinet/door_hinge, closed, open)") bad = {int(a)};
  }
  ASSERT_EQ(bad.size(), 1U);
  std::string why;
  EXPECT_FALSE(Replay(g.problem, bad, &why));
  EXPECT_NE(why.find("holding(cabinet/door_hinge)"), std::string::npos) << why;
  std::vector<int> grasp_then_pick;
  for (const char* name : {"grasp(cabinet/door_hinge)", "pick(toy, table)"}) {
    for (std::size_t a = 0; a < g.problem.actions.size(); ++a) {
      if (g.problem.actions[a].name == name) grasp_then_pick.push_back(int(a));
    }
  }
  EXPECT_FALSE(Replay(g.problem, grasp_then_pick, &why));
  EXPECT_NE(why.find("hand_empty"), std::string::npos) << why;
}

TEST(Symbolic, ForbiddenActionsAreAvoidedOrNamed) {
  const GroundedProblem g = Ground(Cabinet(), {{Kind::kIn, "toy", "cabinet/shelf", 0}});
  SearchOptions options;
  options.forbidden_actions = g.by_name.at("place(toy, cabinet/shelf)");
  const SearchResult r = Search(g.problem, options);
  EXPECT_EQ(r.status, SearchStatus::kUnreachable);
  EXPECT_NE(r.message.find("in(toy, cabinet/shelf)"), std::string::npos) << r.message;
}

TEST(Symbolic, LimitEndsTheSearch) {
  DomainSpec d;
  for (int i = 0; i < 8; ++i) d.objects.push_back("o" + std::to_string(i));
  d.places = {{"a", 0, "", ""}, {"b", 0, "", ""}, {"c", 1, "", ""}};
  for (const std::string& o : d.objects) d.object_place[o] = "a";
  std::vector<GoalFact> goal;
  for (const std::string& o : d.objects) goal.push_back({Kind::kIn, o, "c", 0});  // impossible
  const GroundedProblem g = Ground(d, goal);
  SearchOptions options;
  options.mode = SearchMode::kBreadthFirst;
  options.max_expansions = 50;
  const SearchResult r = Search(g.problem, options);
  EXPECT_EQ(r.status, SearchStatus::kLimit);
  EXPECT_EQ(r.expanded, 50);
  EXPECT_NE(r.message.find("search limit"), std::string::npos) << r.message;
  EXPECT_THROW(Search(g.problem, SearchOptions{SearchMode::kGreedy, 0, {}}), std::invalid_argument);
}

TEST(Symbolic, GroundingRejectsBadDomains) {
  DomainSpec d = Cabinet();
  d.object_place.clear();
  EXPECT_THROW(Ground(d, {}), std::invalid_argument);
  d = Cabinet();
  EXPECT_THROW(Ground(d, {{Kind::kIn, "toy", "nowhere", 0}}), std::invalid_argument);
  EXPECT_THROW(Ground(d, {{Kind::kJoint, "cabinet/door_hinge", "", 5}}), std::invalid_argument);
  d.places.push_back(d.places[0]);
  EXPECT_THROW(Ground(d, {}), std::invalid_argument);
}

// --- Property tests over generated problems --------------------------------------------------

struct Generated {
  DomainSpec domain;
  std::vector<GoalFact> goal;
};

Generated Generate(std::mt19937& rng, int max_objects) {
  auto uniform = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  Generated g;
  const int num_objects = uniform(1, max_objects);
  const int num_places = uniform(1, 3);
  const int num_joints = uniform(0, 2);
  for (int j = 0; j < num_joints; ++j) {
    JointSpec joint{"j" + std::to_string(j), {"closed", "open"}, uniform(0, 4) == 0 ? -1 : 1};
    if (uniform(0, 2) == 0) joint.levels.push_back("half");
    g.domain.joints.push_back(joint);
    g.domain.joint_level[joint.name] = uniform(0, static_cast<int>(joint.levels.size()) - 1);
  }
  for (int p = 0; p < num_places; ++p) {
    PlaceSpec place{"p" + std::to_string(p), uniform(0, 2), "", ""};
    if (num_joints > 0 && uniform(0, 1) == 0)
      place.closed_by = "j" + std::to_string(uniform(0, num_joints - 1));
    g.domain.places.push_back(place);
  }
  std::map<std::string, int> count;
  for (int o = 0; o < num_objects; ++o) {
    const std::string name = "o" + std::to_string(o);
    g.domain.objects.push_back(name);
    // A place with room; else a start place of its own.
    std::vector<std::string> room;
    for (const PlaceSpec& p : g.domain.places) {
      if (p.only_object.empty() && (p.capacity == 0 || count[p.name] < p.capacity))
        room.push_back(p.name);
    }
    if (room.empty() || uniform(0, 4) == 0) {
      g.domain.places.push_back({"start_" + name, 0, "", name});
      g.domain.object_place[name] = "start_" + name;
    } else {
      const std::string& p = room[uniform(0, static_cast<int>(room.size()) - 1)];
      g.domain.object_place[name] = p;
      ++count[p];
    }
  }
  if (uniform(0, 2) == 0) g.domain.base_poses.push_back("goal_pose");
  const int num_goals = uniform(1, 3);
  for (int k = 0; k < num_goals; ++k) {
    switch (uniform(0, 4)) {
      case 0:
      case 1:
        g.goal.push_back({Kind::kIn, "o" + std::to_string(uniform(0, num_objects - 1)),
                          "p" + std::to_string(uniform(0, num_places - 1)), 0});
        break;
      case 2:
        if (num_joints > 0) {
          const int j = uniform(0, num_joints - 1);
          g.goal.push_back({Kind::kJoint, "j" + std::to_string(j), "",
                            uniform(0, static_cast<int>(g.domain.joints[j].levels.size()) - 1)});
        }
        break;
      case 3:
        g.goal.push_back({Kind::kHeld, "o" + std::to_string(uniform(0, num_objects - 1)), "", 0});
        break;
      default:
        if (g.domain.base_poses.size() > 1) g.goal.push_back({Kind::kAt, "goal_pose", "", 0});
        break;
    }
  }
  return g;
}

// An independent reference: iterative-deepening depth-first search over sets of facts.
using FactSet = std::set<FactId>;
bool Dfs(const Problem& p, const FactSet& state, int depth,
         std::set<std::pair<FactSet, int>>* seen) {
  if (std::all_of(p.goal.begin(), p.goal.end(), [&](FactId g) { return state.count(g) != 0; }))
    return true;
  if (depth == 0 || !seen->insert({state, depth}).second) return false;
  for (const Action& a : p.actions) {
    if (!std::all_of(a.pre.begin(), a.pre.end(), [&](FactId f) { return state.count(f) != 0; }))
      continue;
    FactSet next = state;
    for (FactId f : a.del) next.erase(f);
    for (FactId f : a.add) next.insert(f);
    if (Dfs(p, next, depth - 1, seen)) return true;
  }
  return false;
}
int ShortestByIddfs(const Problem& p, int max_depth) {
  const FactSet init(p.init.begin(), p.init.end());
  for (int d = 0; d <= max_depth; ++d) {
    std::set<std::pair<FactSet, int>> seen;
    if (Dfs(p, init, d, &seen)) return d;
  }
  return -1;
}

TEST(SymbolicProperty, GreedyReplaysAndBreadthFirstIsShortest) {
  std::mt19937 rng(2026);
  int solved = 0, unreachable = 0, checked_by_iddfs = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Generated gen = Generate(rng, 3);
    const GroundedProblem g = Ground(gen.domain, gen.goal);
    SearchOptions bfs_options;
    bfs_options.mode = SearchMode::kBreadthFirst;
    const SearchResult greedy = Search(g.problem);
    const SearchResult bfs = Search(g.problem, bfs_options);
    ASSERT_NE(bfs.status, SearchStatus::kLimit) << "trial " << trial;
    ASSERT_NE(greedy.status, SearchStatus::kLimit) << "trial " << trial;
    // Both searches are complete: they agree on solvability.
    ASSERT_EQ(greedy.status, bfs.status)
        << "trial " << trial << ": " << greedy.message << " / " << bfs.message;
    if (bfs.status == SearchStatus::kSolved) {
      ++solved;
      std::string why;
      ASSERT_TRUE(Replay(g.problem, greedy.plan, &why)) << "trial " << trial << ": " << why;
      ASSERT_TRUE(Replay(g.problem, bfs.plan, &why)) << "trial " << trial << ": " << why;
      EXPECT_LE(bfs.plan.size(), greedy.plan.size()) << "trial " << trial;
      if (bfs.plan.size() <= 7 && g.problem.actions.size() <= 40) {
        ++checked_by_iddfs;
        EXPECT_EQ(ShortestByIddfs(g.problem, static_cast<int>(bfs.plan.size())),
                  static_cast<int>(bfs.plan.size()))
            << "trial " << trial;
      }
    } else {
      ++unreachable;
      ASSERT_FALSE(bfs.unmet.empty()) << "trial " << trial;
      for (FactId f : bfs.unmet) {
        EXPECT_NE(bfs.message.find(g.problem.facts[f]), std::string::npos) << bfs.message;
        EXPECT_NE(std::find(g.problem.goal.begin(), g.problem.goal.end(), f), g.problem.goal.end());
      }
      // The reference agrees that no short plan exists.
      if (g.problem.actions.size() <= 30) {
        EXPECT_EQ(ShortestByIddfs(g.problem, 5), -1) << "trial " << trial;
      }
    }
  }
  // The generator makes both kinds, and the reference checked many.
  EXPECT_GT(solved, 100);
  EXPECT_GT(unreachable, 10);
  EXPECT_GT(checked_by_iddfs, 50);
}

TEST(SymbolicProperty, PddlExportNamesEveryThing) {
  std::mt19937 rng(7);
  const std::string domain = PddlDomain();
  EXPECT_EQ(std::count(domain.begin(), domain.end(), '('),
            std::count(domain.begin(), domain.end(), ')'));
  for (int trial = 0; trial < 50; ++trial) {
    const Generated gen = Generate(rng, 3);
    const std::string problem = PddlProblem(gen.domain, gen.goal);
    EXPECT_EQ(std::count(problem.begin(), problem.end(), '('),
              std::count(problem.begin(), problem.end(), ')'))
        << problem;
    for (const std::string& o : gen.domain.objects)
      EXPECT_NE(problem.find(" " + o), std::string::npos);
    EXPECT_EQ(problem.find('/'), std::string::npos);
  }
  const std::string cabinet = PddlProblem(Cabinet(), {{Kind::kIn, "toy", "cabinet/shelf", 0}});
  EXPECT_NE(cabinet.find("(closed-by cabinet_shelf cabinet_door_hinge)"), std::string::npos)
      << cabinet;
  EXPECT_NE(cabinet.find("(:goal (and (in toy cabinet_shelf)))"), std::string::npos) << cabinet;
}

}  // namespace
}  // namespace uamp::symbolic
