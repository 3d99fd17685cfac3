// The domain of domain.h in PDDL. Capacities are counted with numbered `num` constants and a
// `next` relation, so that the domain stays STRIPS (no numeric fluents). One simplification: in
// the PDDL, manipulation does not undo `at` (STRIPS has no "delete every at"); goto takes the pose
// it leaves, so an `at` goal is still met by a goto.

#include <algorithm>
#include <cctype>
#include <set>

#include "uamp/symbolic/domain.h"

namespace uamp::symbolic {

namespace {

std::string Symbol(const std::string& name) {
  std::string out;
  for (const char c : name) {
    out += std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '-' ? c : '_';
  }
  if (out.empty() || std::isalpha(static_cast<unsigned char>(out[0])) == 0) out = "x" + out;
  return out;
}

std::string Level(const std::string& joint, const std::string& level) {
  return Symbol(joint) + "--" + Symbol(level);
}

}  // namespace

std::string PddlDomain() {
  return R"((define (domain uamp-manipulation)
  (:requirements :strips :typing)
  (:types object place joint level num base)
  (:predicates
    (hand-empty) (held ?o - object) (holding ?j - joint)
    (in ?o - object ?p - place) (joint-at ?j - joint ?l - level) (level-of ?l - level ?j - joint)
    (open-level ?j - joint ?l - level) (closed-by ?p - place ?j - joint) (free-access ?p - place)
    (reachable-by ?p - place ?j - joint)
    (limited ?p - place) (unlimited ?p - place) (count ?p - place ?n - num) (next ?n ?m - num)
    (allowed ?o - object ?p - place) (at ?b - base))
  (:action pick-unlimited
    :parameters (?o - object ?p - place)
    :precondition (and (hand-empty) (in ?o ?p) (unlimited ?p) (free-access ?p))
    :effect (and (held ?o) (not (hand-empty)) (not (in ?o ?p))))
  (:action pick-unlimited-closed
    :parameters (?o - object ?p - place ?j - joint ?l - level)
    :precondition (and (hand-empty) (in ?o ?p) (unlimited ?p) (closed-by ?p ?j) (open-level ?j ?l)
                       (joint-at ?j ?l))
    :effect (and (held ?o) (not (hand-empty)) (not (in ?o ?p))))
  (:action pick-limited
    :parameters (?o - object ?p - place ?n ?m - num)
    :precondition (and (hand-empty) (in ?o ?p) (limited ?p) (free-access ?p) (count ?p ?n)
                       (next ?m ?n))
    :effect (and (held ?o) (not (hand-empty)) (not (in ?o ?p)) (not (count ?p ?n)) (count ?p ?m)))
  (:action pick-limited-closed
    :parameters (?o - object ?p - place ?n ?m - num ?j - joint ?l - level)
    :precondition (and (hand-empty) (in ?o ?p) (limited ?p) (closed-by ?p ?j) (open-level ?j ?l)
                       (joint-at ?j ?l) (count ?p ?n) (next ?m ?n))
    :effect (and (held ?o) (not (hand-empty)) (not (in ?o ?p)) (not (count ?p ?n)) (count ?p ?m)))
  (:action place-unlimited
    :parameters (?o - object ?p - place)
    :precondition (and (held ?o) (allowed ?o ?p) (unlimited ?p) (free-access ?p))
    :effect (and (in ?o ?p) (hand-empty) (not (held ?o))))
  (:action place-unlimited-closed
    :parameters (?o - object ?p - place ?j - joint ?l - level)
    :precondition (and (held ?o) (allowed ?o ?p) (unlimited ?p) (closed-by ?p ?j) (open-level ?j ?l)
                       (joint-at ?j ?l))
    :effect (and (in ?o ?p) (hand-empty) (not (held ?o))))
  (:action place-limited
    :parameters (?o - object ?p - place ?n ?m - num)
    :precondition (and (held ?o) (allowed ?o ?p) (limited ?p) (free-access ?p) (count ?p ?n)
                       (next ?n ?m))
    :effect (and (in ?o ?p) (hand-empty) (not (held ?o)) (not (count ?p ?n)) (count ?p ?m)))
  (:action place-limited-closed
    :parameters (?o - object ?p - place ?n ?m - num ?j - joint ?l - level)
    :precondition (and (held ?o) (allowed ?o ?p) (limited ?p) (closed-by ?p ?j) (open-level ?j ?l)
                       (joint-at ?j ?l) (count ?p ?n) (next ?n ?m))
    :effect (and (in ?o ?p) (hand-empty) (not (held ?o)) (not (count ?p ?n)) (count ?p ?m)))
  (:action grasp
    :parameters (?j - joint)
    :precondition (hand-empty)
    :effect (and (holding ?j) (not (hand-empty))))
  (:action move-joint
    :parameters (?j - joint ?a ?b - level)
    :precondition (and (holding ?j) (joint-at ?j ?a) (level-of ?b ?j))
    :effect (and (joint-at ?j ?b) (not (joint-at ?j ?a))))
  (:action release
    :parameters (?j - joint)
    :precondition (holding ?j)
    :effect (and (hand-empty) (not (holding ?j))))
  (:action goto
    :parameters (?from ?to - base)
    :precondition (at ?from)
    :effect (and (at ?to) (not (at ?from)))))
)";
}

std::string PddlProblem(const DomainSpec& domain, const std::vector<GoalFact>& goal) {
  std::string out = "(define (problem uamp-task)\n  (:domain uamp-manipulation)\n  (:objects";
  for (const std::string& o : domain.objects) out += " " + Symbol(o);
  out += " - object\n   ";
  int max_capacity = 0;
  for (const PlaceSpec& p : domain.places) {
    out += " " + Symbol(p.name);
    max_capacity = std::max(max_capacity, p.capacity);
  }
  out += " - place\n   ";
  for (const JointSpec& j : domain.joints) out += " " + Symbol(j.name);
  out += " - joint\n   ";
  for (const JointSpec& j : domain.joints) {
    for (const std::string& l : j.levels) out += " " + Level(j.name, l);
  }
  out += " - level\n   ";
  for (int n = 0; n <= max_capacity; ++n) out += " n" + std::to_string(n);
  out += " - num\n   ";
  for (const std::string& b : domain.base_poses) out += " " + Symbol(b);
  out += " - base)\n  (:init";
  std::map<std::string, int> count;
  bool empty = domain.holding.empty();
  if (!empty) out += " (holding " + Symbol(domain.holding) + ")";
  for (const std::string& o : domain.objects) {
    const std::string& where = domain.object_place.at(o);
    if (where == "held") {
      out += " (held " + Symbol(o) + ")";
      empty = false;
    } else {
      out += " (in " + Symbol(o) + " " + Symbol(where) + ")";
      ++count[where];
    }
  }
  if (empty) out += " (hand-empty)";
  out += "\n   ";
  for (int n = 0; n < max_capacity; ++n) {
    out += " (next n" + std::to_string(n) + " n" + std::to_string(n + 1) + ")";
  }
  for (const PlaceSpec& p : domain.places) {
    const std::string s = Symbol(p.name);
    out += "\n    " + std::string(p.capacity > 0 ? "(limited " : "(unlimited ") + s + ")";
    if (p.capacity > 0) out += " (count " + s + " n" + std::to_string(count[p.name]) + ")";
    if (p.closed_by.empty()) {
      out += " (free-access " + s + ")";
    } else {
      out += " (closed-by " + s + " " + Symbol(p.closed_by) + ")";
    }
    for (const std::string& o : domain.objects) {
      if (p.only_object.empty() || p.only_object == o) {
        out += " (allowed " + Symbol(o) + " " + s + ")";
      }
    }
  }
  for (const JointSpec& j : domain.joints) {
    out += "\n    (joint-at " + Symbol(j.name) + " " +
           Level(j.name, j.levels.at(domain.joint_level.at(j.name))) + ")";
    for (const std::string& l : j.levels) {
      out += " (level-of " + Level(j.name, l) + " " + Symbol(j.name) + ")";
    }
    if (j.open_level >= 0) {
      out += " (open-level " + Symbol(j.name) + " " + Level(j.name, j.levels[j.open_level]) + ")";
    }
  }
  out += "\n    (at " + Symbol(domain.base_poses.front()) + "))\n  (:goal (and";
  for (const GoalFact& g : goal) {
    switch (g.kind) {
      case GoalFact::Kind::kIn:
        out += " (in " + Symbol(g.subject) + " " + Symbol(g.place) + ")";
        break;
      case GoalFact::Kind::kHeld:
        out += " (held " + Symbol(g.subject) + ")";
        break;
      case GoalFact::Kind::kJoint:
        for (const JointSpec& j : domain.joints) {
          if (j.name == g.subject) {
            out += " (joint-at " + Symbol(j.name) + " " + Level(j.name, j.levels.at(g.level)) + ")";
          }
        }
        break;
      case GoalFact::Kind::kAt:
        out += " (at " + Symbol(g.subject) + ")";
        break;
      case GoalFact::Kind::kHandEmpty:
        out += " (hand-empty)";
        break;
    }
  }
  out += ")))\n";
  return out;
}

}  // namespace uamp::symbolic
