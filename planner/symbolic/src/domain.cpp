#include "uamp/symbolic/domain.h"

#include <set>
#include <stdexcept>

namespace uamp::symbolic {

namespace {

class Grounder {
 public:
  explicit Grounder(const DomainSpec& domain) : domain_(domain) {}

  GroundedProblem Run(const std::vector<GoalFact>& goal) {
    Validate();
    hand_empty_ = Fact("hand_empty");
    for (const std::string& o : domain_.objects) Fact("held(" + o + ")");
    for (const JointSpec& j : domain_.joints) {
      Fact("holding(" + j.name + ")");
      for (const std::string& l : j.levels) Fact("joint(" + j.name + ", " + l + ")");
    }
    for (const PlaceSpec& p : domain_.places) {
      for (const std::string& o : domain_.objects) {
        if (p.only_object.empty() || p.only_object == o) Fact(In(o, p.name));
      }
      for (int k = 0; k <= p.capacity && p.capacity > 0; ++k) Fact(Count(p.name, k));
    }
    for (const std::string& b : domain_.base_poses) at_.push_back(Fact("at(" + b + ")"));
    Init();
    Actions();
    for (const GoalFact& g : goal) out_.problem.goal.push_back(GoalFactId(g));
    return std::move(out_);
  }

 private:
  static std::string In(const std::string& o, const std::string& p) {
    return "in(" + o + ", " + p + ")";
  }
  static std::string Count(const std::string& p, int k) {
    return "count(" + p + ", " + std::to_string(k) + ")";
  }

  FactId Fact(const std::string& name) {
    const auto it = ids_.find(name);
    if (it != ids_.end()) return it->second;
    const FactId id = static_cast<FactId>(out_.problem.facts.size());
    out_.problem.facts.push_back(name);
    ids_.emplace(name, id);
    return id;
  }
  FactId Existing(const std::string& name, const std::string& what) const {
    const auto it = ids_.find(name);
    if (it == ids_.end()) throw std::invalid_argument(what + ": no fact " + name);
    return it->second;
  }

  const PlaceSpec* FindPlace(const std::string& name) const {
    for (const PlaceSpec& p : domain_.places) {
      if (p.name == name) return &p;
    }
    return nullptr;
  }
  const JointSpec* FindJoint(const std::string& name) const {
    for (const JointSpec& j : domain_.joints) {
      if (j.name == name) return &j;
    }
    return nullptr;
  }

  void Validate() const {
    std::set<std::string> names;
    for (const std::string& o : domain_.objects) {
      if (!names.insert("o:" + o).second) throw std::invalid_argument("object " + o + " repeated");
    }
    for (const PlaceSpec& p : domain_.places) {
      if (!names.insert("p:" + p.name).second) {
        throw std::invalid_argument("place " + p.name + " repeated");
      }
      if (p.capacity < 0) throw std::invalid_argument("place " + p.name + ": capacity < 0");
      if (!p.closed_by.empty() && FindJoint(p.closed_by) == nullptr) {
        throw std::invalid_argument("place " + p.name + ": no joint " + p.closed_by);
      }
    }
    for (const JointSpec& j : domain_.joints) {
      if (!names.insert("j:" + j.name).second) {
        throw std::invalid_argument("joint " + j.name + " repeated");
      }
      if (j.levels.empty()) throw std::invalid_argument("joint " + j.name + " has no levels");
      if (j.open_level < -1 || j.open_level >= static_cast<int>(j.levels.size())) {
        throw std::invalid_argument("joint " + j.name + ": open level out of range");
      }
      const auto it = domain_.joint_level.find(j.name);
      if (it == domain_.joint_level.end()) {
        throw std::invalid_argument("joint " + j.name + " has no initial level");
      }
      if (it->second < 0 || it->second >= static_cast<int>(j.levels.size())) {
        throw std::invalid_argument("joint " + j.name + ": initial level out of range");
      }
    }
    if (domain_.base_poses.empty()) throw std::invalid_argument("no base poses (need the start)");
    int held = domain_.holding.empty() ? 0 : 1;
    if (!domain_.holding.empty() && FindJoint(domain_.holding) == nullptr) {
      throw std::invalid_argument("holding: no joint " + domain_.holding);
    }
    std::map<std::string, int> count;
    for (const std::string& o : domain_.objects) {
      const auto it = domain_.object_place.find(o);
      if (it == domain_.object_place.end()) {
        throw std::invalid_argument("object " + o + " has no initial place");
      }
      if (it->second == "held") {
        ++held;
        continue;
      }
      const PlaceSpec* p = FindPlace(it->second);
      if (p == nullptr) throw std::invalid_argument("object " + o + ": no place " + it->second);
      if (!p->only_object.empty() && p->only_object != o) {
        throw std::invalid_argument("object " + o + " starts in " + p->name + ", which is " +
                                    p->only_object + "'s");
      }
      if (p->capacity > 0 && ++count[p->name] > p->capacity) {
        throw std::invalid_argument("place " + p->name + " holds more than its capacity " +
                                    std::to_string(p->capacity) + " initially");
      }
    }
    if (held > 1) throw std::invalid_argument("more than one thing held initially");
  }

  void Init() {
    Problem& problem = out_.problem;
    bool empty = domain_.holding.empty();
    if (!domain_.holding.empty()) problem.init.push_back(Fact("holding(" + domain_.holding + ")"));
    std::map<std::string, int> count;
    for (const std::string& o : domain_.objects) {
      const std::string& where = domain_.object_place.at(o);
      if (where == "held") {
        problem.init.push_back(Fact("held(" + o + ")"));
        empty = false;
      } else {
        problem.init.push_back(Fact(In(o, where)));
        ++count[where];
      }
    }
    if (empty) problem.init.push_back(hand_empty_);
    for (const PlaceSpec& p : domain_.places) {
      if (p.capacity > 0) problem.init.push_back(Fact(Count(p.name, count[p.name])));
    }
    for (const JointSpec& j : domain_.joints) {
      problem.init.push_back(
          Fact("joint(" + j.name + ", " + j.levels[domain_.joint_level.at(j.name)] + ")"));
    }
    problem.init.push_back(at_.front());
  }

  void Add(GroundAction ground, Action action, const std::string& group) {
    for (FactId b : at_) action.del.push_back(b);
    out_.by_name[group].push_back(static_cast<int>(out_.problem.actions.size()));
    out_.problem.actions.push_back(std::move(action));
    out_.actions.push_back(std::move(ground));
  }

  // Adds the precondition that `place` is reachable.
  void Reachable(const PlaceSpec& place, Action* action) {
    if (place.closed_by.empty()) return;
    const JointSpec& joint = *FindJoint(place.closed_by);
    if (joint.open_level < 0) {
      // Never opens: the place is unreachable; a fact nothing adds says so.
      action->pre.push_back(Fact("opens(" + joint.name + ")"));
      return;
    }
    action->pre.push_back(
        Fact("joint(" + joint.name + ", " + joint.levels[joint.open_level] + ")"));
  }

  void Actions() {
    for (const PlaceSpec& p : domain_.places) {
      for (const std::string& o : domain_.objects) {
        if (!p.only_object.empty() && p.only_object != o) continue;
        const FactId held = Fact("held(" + o + ")");
        const FactId in = Fact(In(o, p.name));
        GroundAction pick{GroundAction::Kind::kPick, o, p.name, "", -1, -1, ""};
        GroundAction place{GroundAction::Kind::kPlace, o, p.name, "", -1, -1, ""};
        const std::string pick_name = ActionName(domain_, pick);
        const std::string place_name = ActionName(domain_, place);
        const int groundings = p.capacity > 0 ? p.capacity : 1;
        for (int k = 0; k < groundings; ++k) {
          Action a_pick{pick_name, {hand_empty_, in}, {held}, {hand_empty_, in}};
          Action a_place{place_name, {held}, {in, hand_empty_}, {held}};
          Reachable(p, &a_pick);
          Reachable(p, &a_place);
          if (p.capacity > 0) {
            // pick from a place holding k+1; place into one holding k.
            const FactId before_pick = Fact(Count(p.name, k + 1));
            const FactId after_pick = Fact(Count(p.name, k));
            a_pick.name += "[" + std::to_string(k + 1) + "]";
            a_pick.pre.push_back(before_pick);
            a_pick.del.push_back(before_pick);
            a_pick.add.push_back(after_pick);
            a_place.name += "[" + std::to_string(k) + "]";
            a_place.pre.push_back(after_pick);
            a_place.del.push_back(after_pick);
            a_place.add.push_back(before_pick);
          }
          Add(pick, std::move(a_pick), pick_name);
          Add(place, std::move(a_place), place_name);
        }
      }
    }
    for (const JointSpec& j : domain_.joints) {
      const FactId holding = Fact("holding(" + j.name + ")");
      GroundAction grasp{GroundAction::Kind::kGrasp, "", "", j.name, -1, -1, ""};
      const std::string grasp_name = ActionName(domain_, grasp);
      Add(grasp, Action{grasp_name, {hand_empty_}, {holding}, {hand_empty_}}, grasp_name);
      const int n = static_cast<int>(j.levels.size());
      for (int a = 0; a < n; ++a) {
        for (int b = 0; b < n; ++b) {
          if (a == b) continue;
          GroundAction move{GroundAction::Kind::kMoveJoint, "", "", j.name, a, b, ""};
          const FactId from = Fact("joint(" + j.name + ", " + j.levels[a] + ")");
          const FactId to = Fact("joint(" + j.name + ", " + j.levels[b] + ")");
          const std::string name = ActionName(domain_, move);
          Add(move, Action{name, {holding, from}, {to}, {from}}, name);
        }
      }
      GroundAction release{GroundAction::Kind::kRelease, "", "", j.name, -1, -1, ""};
      const std::string release_name = ActionName(domain_, release);
      Add(release, Action{release_name, {holding}, {hand_empty_}, {holding}}, release_name);
    }
    for (std::size_t b = 1; b < domain_.base_poses.size(); ++b) {
      GroundAction go{GroundAction::Kind::kGoto, "", "", "", -1, -1, domain_.base_poses[b]};
      const std::string name = ActionName(domain_, go);
      Action action{name, {}, {at_[b]}, {}};
      for (std::size_t other = 0; other < at_.size(); ++other) {
        if (other != b) action.del.push_back(at_[other]);
      }
      out_.by_name[name].push_back(static_cast<int>(out_.problem.actions.size()));
      out_.problem.actions.push_back(std::move(action));
      out_.actions.push_back(go);
    }
  }

  FactId GoalFactId(const GoalFact& g) const {
    switch (g.kind) {
      case GoalFact::Kind::kIn:
        if (FindPlace(g.place) == nullptr) throw std::invalid_argument("goal: no place " + g.place);
        return Existing(In(g.subject, g.place), "goal");
      case GoalFact::Kind::kHeld:
        return Existing("held(" + g.subject + ")", "goal");
      case GoalFact::Kind::kJoint: {
        const JointSpec* j = FindJoint(g.subject);
        if (j == nullptr) throw std::invalid_argument("goal: no joint " + g.subject);
        if (g.level < 0 || g.level >= static_cast<int>(j->levels.size())) {
          throw std::invalid_argument("goal: level out of range for " + g.subject);
        }
        return Existing("joint(" + g.subject + ", " + j->levels[g.level] + ")", "goal");
      }
      case GoalFact::Kind::kAt:
        return Existing("at(" + g.subject + ")", "goal");
      case GoalFact::Kind::kHandEmpty:
        return hand_empty_;
    }
    throw std::invalid_argument("goal: unknown kind");
  }

  const DomainSpec& domain_;
  GroundedProblem out_;
  std::map<std::string, FactId> ids_;
  FactId hand_empty_ = -1;
  std::vector<FactId> at_;
};

}  // namespace

std::string ActionName(const DomainSpec& domain, const GroundAction& action) {
  switch (action.kind) {
    case GroundAction::Kind::kPick:
      return "pick(" + action.object + ", " + action.place + ")";
    case GroundAction::Kind::kPlace:
      return "place(" + action.object + ", " + action.place + ")";
    case GroundAction::Kind::kGrasp:
      return "grasp(" + action.joint + ")";
    case GroundAction::Kind::kMoveJoint:
      for (const JointSpec& j : domain.joints) {
        if (j.name == action.joint) {
          return "move_joint(" + action.joint + ", " + j.levels.at(action.from_level) + ", " +
                 j.levels.at(action.to_level) + ")";
        }
      }
      return "move_joint(" + action.joint + ")";
    case GroundAction::Kind::kRelease:
      return "release(" + action.joint + ")";
    case GroundAction::Kind::kGoto:
      return "goto(" + action.base + ")";
  }
  return "unknown";
}

GroundedProblem Ground(const DomainSpec& domain, const std::vector<GoalFact>& goal) {
  return Grounder(domain).Run(goal);
}

}  // namespace uamp::symbolic
