#pragma once

/// @file
/// A grounded STRIPS problem and a planner over it. Facts are numbered propositions; an action
/// applies in a state that holds all of its preconditions, and its successor state is
/// (state − del) ∪ add. Every action costs 1.
///
/// Two searches:
///  - greedy best-first (kGreedy): states ordered by the relaxed-plan heuristic h_FF (the length of
///    a plan of the delete relaxation extracted from the h_add best supporters, Hoffmann & Nebel
///    2001), ties broken by g then by insertion order. Fast, not optimal.
///  - breadth-first (kBreadthFirst): the shortest plan (fewest actions).
/// Both are bounded by SearchOptions::max_expansions, so a search always ends: solved, proven
/// unreachable (the delete relaxation cannot reach a goal fact, or every reachable state was
/// expanded) or stopped at the limit. A result that is not solved names the unmet goal facts.
///
/// Determinism: the same problem and options give the same result. Thread safety: Search and
/// Replay only read their arguments.

#include <cstdint>
#include <string>
#include <vector>

namespace uamp::symbolic {

using FactId = int;

struct Action {
  std::string name;         ///< Unique within the problem, e.g. "pick(toy, table)".
  std::vector<FactId> pre;  ///< Facts that must hold.
  std::vector<FactId> add;  ///< Facts made true.
  std::vector<FactId> del;  ///< Facts made false (applied before `add`).
};

struct Problem {
  std::vector<std::string> facts;  ///< Names of the facts, indexed by FactId.
  std::vector<Action> actions;
  std::vector<FactId> init;  ///< The facts true at the start; all others are false.
  std::vector<FactId> goal;  ///< A conjunction.
};

enum class SearchMode { kGreedy, kBreadthFirst };

enum class SearchStatus {
  kSolved,
  kUnreachable,  ///< No plan exists (proven).
  kLimit,        ///< max_expansions reached before a plan was found or ruled out.
};

/// "solved", "unreachable", "limit".
const char* SearchStatusName(SearchStatus status);

struct SearchOptions {
  SearchMode mode = SearchMode::kGreedy;
  std::int64_t max_expansions = 1'000'000;  ///< > 0: states expanded before giving up.
  /// Indices into Problem::actions that the search must not use (a motion planner rejected them).
  std::vector<int> forbidden_actions;
};

struct SearchResult {
  SearchStatus status = SearchStatus::kUnreachable;
  std::vector<int> plan;  ///< kSolved: indices into Problem::actions, in order.
  /// Not solved: when the delete relaxation cannot reach some goal facts from the initial state,
  /// exactly those; otherwise the goal facts false in the reached state that holds the most goal
  /// facts (the first such state found).
  std::vector<FactId> unmet;
  std::string message;  ///< One sentence naming the outcome and, if not solved, the unmet facts.
  std::int64_t expanded = 0;   ///< States expanded.
  std::int64_t generated = 0;  ///< Successor states generated.
};

/// Plans `problem`. Throws std::invalid_argument when a fact id is out of range, an action index
/// in forbidden_actions is out of range, or max_expansions <= 0.
SearchResult Search(const Problem& problem, const SearchOptions& options = {});

/// Applies `plan` to the initial state fact by fact. Returns true when every action's
/// preconditions hold where it is applied and the goal holds at the end; otherwise false with the
/// first violation in `why` (may be null).
bool Replay(const Problem& problem, const std::vector<int>& plan, std::string* why = nullptr);

/// The h_FF value of the initial state (the relaxed plan's length), or -1 when the delete
/// relaxation cannot reach the goal.
int RelaxedPlanLength(const Problem& problem);

}  // namespace uamp::symbolic
