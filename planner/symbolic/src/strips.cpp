#include "uamp/symbolic/strips.h"

#include <algorithm>
#include <cstddef>
#include <deque>
#include <limits>
#include <queue>
#include <stdexcept>
#include <tuple>
#include <unordered_map>

namespace uamp::symbolic {

const char* SearchStatusName(SearchStatus status) {
  switch (status) {
    case SearchStatus::kSolved:
      return "solved";
    case SearchStatus::kUnreachable:
      return "unreachable";
    case SearchStatus::kLimit:
      return "limit";
  }
  return "unknown";
}

namespace {

using Word = std::uint64_t;
using State = std::vector<Word>;

struct StateHash {
  std::size_t operator()(const State& state) const {
    std::uint64_t h = 1469598103934665603ULL;
    for (const Word w : state) {
      h ^= w;
      h *= 1099511628211ULL;
      h ^= h >> 29;
    }
    return static_cast<std::size_t>(h);
  }
};

bool Has(const State& state, FactId f) { return (state[f >> 6] >> (f & 63)) & 1U; }
void Set(State* state, FactId f) { (*state)[f >> 6] |= Word{1} << (f & 63); }
void Clear(State* state, FactId f) { (*state)[f >> 6] &= ~(Word{1} << (f & 63)); }

constexpr int kInfinity = std::numeric_limits<int>::max();

// The problem in the form the search needs: per fact, the actions it is a precondition of; the
// allowed actions; the goal.
class Compiled {
 public:
  Compiled(const Problem& problem, const std::vector<int>& forbidden)
      : problem_(problem),
        words_((problem.facts.size() + 63) / 64 + 1),
        allowed_(problem.actions.size(), true),
        pre_of_(problem.facts.size()) {
    const int num_facts = static_cast<int>(problem.facts.size());
    auto check = [&](FactId f, const std::string& where) {
      if (f < 0 || f >= num_facts) {
        throw std::invalid_argument(where + ": fact id " + std::to_string(f) +
                                    " out of range [0, " + std::to_string(num_facts) + ")");
      }
    };
    for (std::size_t a = 0; a < problem.actions.size(); ++a) {
      const Action& action = problem.actions[a];
      for (FactId f : action.pre) check(f, "action " + action.name);
      for (FactId f : action.add) check(f, "action " + action.name);
      for (FactId f : action.del) check(f, "action " + action.name);
      for (FactId f : action.pre) pre_of_[f].push_back(static_cast<int>(a));
    }
    for (FactId f : problem.init) check(f, "init");
    for (FactId f : problem.goal) check(f, "goal");
    for (int a : forbidden) {
      if (a < 0 || a >= static_cast<int>(problem.actions.size())) {
        throw std::invalid_argument("forbidden action " + std::to_string(a) + " out of range");
      }
      allowed_[a] = false;
    }
  }

  State Initial() const {
    State state(words_, 0);
    for (FactId f : problem_.init) Set(&state, f);
    return state;
  }

  bool Applicable(const State& state, int a) const {
    if (!allowed_[a]) return false;
    for (FactId f : problem_.actions[a].pre) {
      if (!Has(state, f)) return false;
    }
    return true;
  }

  State Apply(const State& state, int a) const {
    State next = state;
    for (FactId f : problem_.actions[a].del) Clear(&next, f);
    for (FactId f : problem_.actions[a].add) Set(&next, f);
    return next;
  }

  int UnmetGoals(const State& state) const {
    int n = 0;
    for (FactId f : problem_.goal) n += Has(state, f) ? 0 : 1;
    return n;
  }

  // h_FF of `state`: the length of a relaxed plan built from h_add's best supporters; kInfinity
  // when the relaxation cannot reach a goal fact (those go to `unreachable` if non-null).
  int RelaxedPlan(const State& state, std::vector<FactId>* unreachable = nullptr) const {
    const std::size_t num_facts = problem_.facts.size();
    const std::size_t num_actions = problem_.actions.size();
    cost_.assign(num_facts, kInfinity);
    supporter_.assign(num_facts, -1);
    missing_.resize(num_actions);
    action_cost_.assign(num_actions, 0);
    using Entry = std::pair<int, FactId>;
    std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue;
    for (std::size_t f = 0; f < num_facts; ++f) {
      if (Has(state, static_cast<FactId>(f))) {
        cost_[f] = 0;
        queue.emplace(0, static_cast<FactId>(f));
      }
    }
    auto fire = [&](int a) {
      const int c = action_cost_[a] + 1;
      for (FactId g : problem_.actions[a].add) {
        if (c < cost_[g]) {
          cost_[g] = c;
          supporter_[g] = a;
          queue.emplace(c, g);
        }
      }
    };
    for (std::size_t a = 0; a < num_actions; ++a) {
      missing_[a] = static_cast<int>(problem_.actions[a].pre.size());
      if (allowed_[a] && missing_[a] == 0) fire(static_cast<int>(a));
    }
    while (!queue.empty()) {
      const auto [c, f] = queue.top();
      queue.pop();
      if (c > cost_[f]) continue;
      for (int a : pre_of_[f]) {
        if (!allowed_[a]) continue;
        // h_add: an action costs the sum of its preconditions' costs (capped against overflow).
        action_cost_[a] = std::min(action_cost_[a] + c, kInfinity / 4);
        if (--missing_[a] == 0) fire(a);
      }
    }
    bool reachable = true;
    for (FactId g : problem_.goal) {
      if (cost_[g] == kInfinity) {
        reachable = false;
        if (unreachable != nullptr) unreachable->push_back(g);
      }
    }
    if (!reachable) return kInfinity;
    // Relaxed plan extraction: the supporters of the goal facts, then of their preconditions.
    marked_.assign(num_actions, false);
    reached_.assign(num_facts, false);
    std::vector<FactId> open(problem_.goal.begin(), problem_.goal.end());
    int length = 0;
    while (!open.empty()) {
      const FactId f = open.back();
      open.pop_back();
      if (reached_[f] || cost_[f] == 0) continue;
      reached_[f] = true;
      const int a = supporter_[f];
      if (marked_[a]) continue;
      marked_[a] = true;
      ++length;
      for (FactId p : problem_.actions[a].pre) open.push_back(p);
    }
    return length;
  }

  bool IsGoal(const State& state) const { return UnmetGoals(state) == 0; }
  int num_actions() const { return static_cast<int>(problem_.actions.size()); }

 private:
  const Problem& problem_;
  std::size_t words_;
  std::vector<bool> allowed_;
  std::vector<std::vector<int>> pre_of_;
  // Scratch of RelaxedPlan (a Compiled is used by one search at a time).
  mutable std::vector<int> cost_, supporter_, missing_, action_cost_;
  mutable std::vector<bool> marked_, reached_;
};

struct Node {
  int parent = -1;
  int action = -1;
  int g = 0;
};

std::string FactList(const Problem& problem, const std::vector<FactId>& facts) {
  std::string out;
  for (std::size_t i = 0; i < facts.size(); ++i) {
    if (i > 0) out += ", ";
    out += problem.facts[facts[i]];
  }
  return out;
}

}  // namespace

SearchResult Search(const Problem& problem, const SearchOptions& options) {
  if (options.max_expansions <= 0) {
    throw std::invalid_argument("max_expansions must be > 0, got " +
                                std::to_string(options.max_expansions));
  }
  const Compiled compiled(problem, options.forbidden_actions);
  SearchResult result;
  const State initial = compiled.Initial();
  {
    std::vector<FactId> unreachable;
    if (compiled.RelaxedPlan(initial, &unreachable) == kInfinity) {
      result.status = SearchStatus::kUnreachable;
      result.unmet = unreachable;
      result.message = "unreachable goal: no sequence of actions can make " +
                       FactList(problem, unreachable) + " true";
      return result;
    }
  }
  std::vector<Node> nodes;
  std::vector<State> states;
  std::unordered_map<State, int, StateHash> seen;
  nodes.push_back(Node{});
  states.push_back(initial);
  seen.emplace(initial, 0);
  int best = 0;
  int best_unmet = compiled.UnmetGoals(initial);
  auto finish = [&](int node) {
    result.status = SearchStatus::kSolved;
    for (int n = node; nodes[n].parent >= 0; n = nodes[n].parent) {
      result.plan.push_back(nodes[n].action);
    }
    std::reverse(result.plan.begin(), result.plan.end());
    result.message = "solved: " + std::to_string(result.plan.size()) + " actions";
  };
  if (compiled.IsGoal(initial)) {
    finish(0);
    return result;
  }
  // Greedy: (h, g, id), smallest first; breadth-first: FIFO.
  using Key = std::tuple<int, int, int>;
  std::priority_queue<Key, std::vector<Key>, std::greater<>> greedy;
  std::deque<int> fifo;
  const bool is_greedy = options.mode == SearchMode::kGreedy;
  if (is_greedy) {
    greedy.emplace(compiled.RelaxedPlan(initial), 0, 0);
  } else {
    fifo.push_back(0);
  }
  while (is_greedy ? !greedy.empty() : !fifo.empty()) {
    int id = 0;
    if (is_greedy) {
      id = std::get<2>(greedy.top());
      greedy.pop();
    } else {
      id = fifo.front();
      fifo.pop_front();
    }
    if (result.expanded >= options.max_expansions) {
      result.status = SearchStatus::kLimit;
      break;
    }
    ++result.expanded;
    for (int a = 0; a < compiled.num_actions(); ++a) {
      if (!compiled.Applicable(states[id], a)) continue;
      State next = compiled.Apply(states[id], a);
      if (seen.count(next) != 0) continue;
      ++result.generated;
      int h = 0;
      if (is_greedy) {
        h = compiled.RelaxedPlan(next);
        if (h == kInfinity) continue;  // a dead end: the goal is unreachable from it
      }
      const int child = static_cast<int>(nodes.size());
      nodes.push_back(Node{id, a, nodes[id].g + 1});
      seen.emplace(next, child);
      states.push_back(std::move(next));
      if (compiled.IsGoal(states[child])) {
        finish(child);
        return result;
      }
      const int unmet = compiled.UnmetGoals(states[child]);
      if (unmet < best_unmet) {
        best_unmet = unmet;
        best = child;
      }
      if (is_greedy) {
        greedy.emplace(h, nodes[child].g, child);
      } else {
        fifo.push_back(child);
      }
    }
  }
  if (result.status != SearchStatus::kLimit) result.status = SearchStatus::kUnreachable;
  for (FactId g : problem.goal) {
    if (!Has(states[best], g)) result.unmet.push_back(g);
  }
  if (result.status == SearchStatus::kLimit) {
    result.message = "search limit of " + std::to_string(options.max_expansions) +
                     " expanded states reached; still unmet in the closest state: " +
                     FactList(problem, result.unmet);
  } else {
    result.message = "unreachable goal: every reachable state (" + std::to_string(states.size()) +
                     ") leaves unmet some of " + FactList(problem, result.unmet) +
                     " (the closest state leaves exactly these unmet)";
  }
  return result;
}

bool Replay(const Problem& problem, const std::vector<int>& plan, std::string* why) {
  const Compiled compiled(problem, {});
  State state = compiled.Initial();
  for (std::size_t i = 0; i < plan.size(); ++i) {
    const int a = plan[i];
    if (a < 0 || a >= compiled.num_actions()) {
      if (why != nullptr) *why = "action " + std::to_string(i) + ": index out of range";
      return false;
    }
    for (FactId f : problem.actions[a].pre) {
      if (!Has(state, f)) {
        if (why != nullptr) {
          *why = "action " + std::to_string(i) + " (" + problem.actions[a].name +
                 "): precondition " + problem.facts[f] + " is false";
        }
        return false;
      }
    }
    state = compiled.Apply(state, a);
  }
  for (FactId g : problem.goal) {
    if (!Has(state, g)) {
      if (why != nullptr) *why = "goal fact " + problem.facts[g] + " is false at the end";
      return false;
    }
  }
  return true;
}

int RelaxedPlanLength(const Problem& problem) {
  const Compiled compiled(problem, {});
  const int h = compiled.RelaxedPlan(compiled.Initial());
  return h == kInfinity ? -1 : h;
}

}  // namespace uamp::symbolic
