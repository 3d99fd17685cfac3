#include "uamp/planner/goal_planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <sstream>
#include <stdexcept>

#include "uamp/model/geometry_box.h"
#include "uamp/model/kinematics.h"
#include "uamp/model/world.h"
#include "uamp/model_io/scene.h"
#include "uamp/symbolic/strips.h"

namespace uamp::planner {

namespace {

using Clock = std::chrono::steady_clock;
using symbolic::GroundAction;

constexpr double kSupportBelow = 0.03;     // [m] an object's root may sit this far below a top
constexpr double kSupportAbove = 0.1;      // [m] ... or this far above it, to count as on it
constexpr double kRestClearance = 0.002;   // [m] gap left under a placed object
constexpr double kFootprintMargin = 0.01;  // [m] kept between a placed object and a region's edge

std::string Number(double value) {
  std::ostringstream out;
  out.precision(4);
  out << value;
  return out.str();
}

std::string Vector(const Eigen::Vector3d& p) {
  return "[" + Number(p.x()) + ", " + Number(p.y()) + ", " + Number(p.z()) + "]";
}

// The link's collision geometry's bounding box in the link frame L.
Eigen::AlignedBox3d LinkBox_L(const Link& link) {
  Eigen::AlignedBox3d box;
  for (const Shape& shape : link.collisions)
    box.extend(TransformedBox(GeometryBox_G(shape.geometry), shape.X_LG));
  return box;
}

// The world bounding box of every link's collision geometry of `object` in `world`.
Eigen::AlignedBox3d ObjectBox_W(const WorldState& world, int object) {
  const Model& model = *world.objects[object].model;
  KinematicsData kin = MakeKinematicsData(model);
  CalcObjectLinkPoses(world, object, &kin);
  Eigen::AlignedBox3d box;
  for (int l = 0; l < model.num_links(); ++l) {
    box.extend(TransformedBox(LinkBox_L(model.link(l)), kin.X_WL[l]));
  }
  return box;
}

// A place of the symbolic domain and how steps reach it.
struct PlaceInfo {
  std::string name;
  int object = -1;    // scene index
  int link = -1;      // container: the link; surface: -1 (the whole object)
  std::string joint;  // the closing joint's symbolic name, or ""
  double height = 0.3;
};

struct JointInfo {
  std::string name;  // "object/joint"
  int object = -1;
  int joint = -1;  // index in the object's model
  double closed = 0.0;
  double open_threshold = 0.0;
  std::vector<double> open_candidates;
  std::vector<double> level_values;  // per level; the open level's entry is unused
  int open_level = -1;
  std::string handle;
  std::optional<Eigen::Isometry3d> X_HE;
};

struct Derived {
  GoalDomain domain;
  WorldState start;       // the state planned from: the task's start or a measured one
  WorldState task_start;  // the task's start (objects' reference orientations)
  std::vector<PlaceInfo> places;
  std::vector<JointInfo> joints;
  std::map<std::string, Eigen::Isometry3d> base_poses;  // goal base poses by symbolic name
  std::map<std::string, std::string> goal_place;        // object -> its goal place
};

const PlaceInfo& FindPlace(const Derived& d, const std::string& name) {
  for (const PlaceInfo& p : d.places) {
    if (p.name == name) return p;
  }
  throw std::logic_error("no place " + name);
}

JointInfo& FindJointInfo(Derived* d, const std::string& name) {
  for (JointInfo& j : d->joints) {
    if (j.name == name) return j;
  }
  throw std::logic_error("no joint " + name);
}

bool IsFree(const SceneObject& object, const Model& model) {
  return object.movable && model.num_positions() == 0;
}

class Deriver {
 public:
  // `world`: the state to plan from (PlanGoalTaskFrom), or null for the task's start.
  Deriver(const Task& task, const WorldState* world) : task_(task), world_(world) {}

  Derived Run() {
    SceneInstance scene = InstantiateScene(task_);
    d_.task_start = scene.start;
    d_.start = scene.start;
    if (world_ != nullptr) {
      if (world_->objects.size() != scene.start.objects.size()) {
        throw std::invalid_argument("the world state has " +
                                    std::to_string(world_->objects.size()) + " objects, the task " +
                                    std::to_string(scene.start.objects.size()));
      }
      d_.start = *world_;
    }
    const WorldState& w = d_.start;
    kin_.resize(w.objects.size());
    for (std::size_t i = 0; i < w.objects.size(); ++i) {
      kin_[i] = MakeKinematicsData(*w.objects[i].model);
      CalcObjectLinkPoses(w, static_cast<int>(i), &kin_[i]);
    }
    for (std::size_t i = 0; i < task_.scene.size(); ++i) {
      if (IsFree(task_.scene[i], *w.objects[i].model))
        d_.domain.spec.objects.push_back(task_.scene[i].name);
    }
    // Containers: declared, then named by goals.
    for (std::size_t i = 0; i < task_.scene.size(); ++i) {
      for (const ContainerSpec& c : task_.scene[i].containers) AddContainer(static_cast<int>(i), c);
    }
    for (const GoalFact& g : task_.goals) {
      if (g.kind == GoalFact::Kind::kInside) {
        ContainerSpec c;
        c.link = g.target_link;
        AddContainer(Index(g.target_object), c);
      } else if (g.kind == GoalFact::Kind::kOn) {
        AddSurface(Index(g.target_object));
      }
    }
    // Initial places of the free objects; what the hand holds.
    const int held = w.held.empty() ? -1 : w.held.back().object;
    for (const std::string& o : d_.domain.spec.objects) {
      d_.domain.spec.object_place[o] = Index(o) == held ? "held" : InitialPlace(Index(o), d_.start);
    }
    if (world_ != nullptr) {
      // The places the objects started on in the task stay places (somewhere to put a held
      // object down while a door is opened again).
      for (const std::string& o : d_.domain.spec.objects) InitialPlace(Index(o), d_.task_start);
    }
    Goals();
    if (held >= 0 && !IsFree(task_.scene[held], ModelOf(held))) {
      // The handle of one of its joints is in the hand.
      for (const JointInfo& j : d_.joints) {
        if (j.object == held) d_.domain.spec.holding = j.name;
      }
      if (d_.domain.spec.holding.empty()) {
        throw std::invalid_argument("the hand holds \"" + task_.scene[held].name +
                                    "\", whose joints no container or goal names");
      }
    }
    for (JointInfo& j : d_.joints) {
      symbolic::JointSpec spec;
      spec.name = j.name;
      spec.open_level = j.open_level;
      for (std::size_t l = 0; l < j.level_values.size(); ++l) {
        spec.levels.push_back(static_cast<int>(l) == j.open_level
                                  ? "open"
                                  : (l == 0 ? "closed" : Number(j.level_values[l])));
      }
      d_.domain.spec.joints.push_back(spec);
      d_.domain.spec.joint_level[j.name] = initial_level_.at(j.name);
    }
    for (const PlaceInfo& p : d_.places) {
      symbolic::PlaceSpec spec;
      spec.name = p.name;
      spec.closed_by = p.joint;
      spec.capacity = capacity_[p.name];
      spec.only_object = only_object_[p.name];
      d_.domain.spec.places.push_back(spec);
    }
    return std::move(d_);
  }

 private:
  int Index(const std::string& name) const {
    for (std::size_t i = 0; i < task_.scene.size(); ++i) {
      if (task_.scene[i].name == name) return static_cast<int>(i);
    }
    throw std::invalid_argument("no object named \"" + name + "\" in the scene");
  }

  const Model& ModelOf(int object) const { return *d_.start.objects[object].model; }

  bool HasPlace(const std::string& name) const {
    for (const PlaceInfo& p : d_.places) {
      if (p.name == name) return true;
    }
    return false;
  }

  void AddContainer(int object, const ContainerSpec& c) {
    const SceneObject& so = task_.scene[object];
    const std::string name = so.name + "/" + c.link;
    if (HasPlace(name)) return;
    const Model& model = ModelOf(object);
    const std::optional<int> link = model.FindLink(c.link);
    if (!link)
      throw std::invalid_argument("object \"" + so.name + "\" has no link \"" + c.link + "\"");
    if (IsFree(so, model)) {
      throw std::invalid_argument("\"" + name +
                                  "\" is a movable object's link; containers must stay put");
    }
    PlaceInfo place;
    place.name = name;
    place.object = object;
    place.link = *link;
    place.height = c.height;
    std::string joint = c.joint;
    if (joint.empty() && model.num_positions() == 1)
      joint = model.joint(model.position_joint(0)).name;
    if (!joint.empty()) place.joint = AddJoint(object, joint, c);
    capacity_[name] = c.capacity;
    d_.places.push_back(place);
  }

  void AddSurface(int object) {
    const SceneObject& so = task_.scene[object];
    if (HasPlace(so.name)) return;
    if (IsFree(so, ModelOf(object))) {
      throw std::invalid_argument(
          "\"" + so.name + "\" is a movable object; objects can be put on fixed objects only");
    }
    PlaceInfo place;
    place.name = so.name;
    place.object = object;
    d_.places.push_back(place);
  }

  // The symbolic name of joint `joint` of `object`, adding it with its levels when new.
  std::string AddJoint(int object, const std::string& joint_name, const ContainerSpec& c) {
    const std::string name = task_.scene[object].name + "/" + joint_name;
    for (JointInfo& j : d_.joints) {
      if (j.name == name) return name;
    }
    const Model& model = ModelOf(object);
    const std::optional<int> index = model.FindJoint(joint_name);
    if (!index || model.joint(*index).q_index < 0) {
      throw std::invalid_argument("object \"" + task_.scene[object].name +
                                  "\" has no movable joint \"" + joint_name + "\"");
    }
    const Joint& joint = model.joint(*index);
    JointInfo info;
    info.name = name;
    info.object = object;
    info.joint = *index;
    info.closed = c.closed.value_or(joint.limits.lower);
    const double lower = joint.limits.lower;
    const double upper = joint.limits.upper;
    const double far =
        std::abs(upper - info.closed) >= std::abs(lower - info.closed) ? upper : lower;
    if (!std::isfinite(far)) {
      throw std::invalid_argument("joint \"" + name + "\" has no finite limits to open it by");
    }
    info.open_threshold = c.open.value_or(info.closed + 0.5 * (far - info.closed));
    // A declared open value is tried first; then the fractions of the range that count as open.
    if (c.open) info.open_candidates.push_back(*c.open);
    for (const double fraction : kOpeningFractions) {
      const double v = info.closed + fraction * (far - info.closed);
      if (CountsOpen(info, v) && std::abs(v - info.open_threshold) > 1e-9)
        info.open_candidates.push_back(v);
    }
    if (info.open_candidates.empty()) info.open_candidates.push_back(far);
    info.level_values = {info.closed, 0.0};
    info.open_level = 1;
    info.handle = c.handle.empty() ? DefaultHandle(model, *index) : c.handle;
    if (!model.FindLink(info.handle)) {
      throw std::invalid_argument("object \"" + task_.scene[object].name + "\" has no link \"" +
                                  info.handle + "\" (the handle of " + name + ")");
    }
    info.X_HE = c.X_HE;
    // The start value's level. In a measured state (PlanGoalTaskFrom) a joint counts open only as
    // far open as the value it would be opened to (its first candidate, within the default
    // tolerance): a door pushed part of the way back is opened again, not worked through.
    const double q0 = d_.start.objects[object].q[joint.q_index];
    const double direction = info.open_threshold >= info.closed ? 1.0 : -1.0;
    if (world_ != nullptr && CountsOpen(info, q0) &&
        direction * (q0 - info.open_candidates.front()) < -kDefaultJointTolerance) {
      initial_level_[name] = AddLevel(&info, q0);
    } else {
      initial_level_[name] = LevelOf(&info, q0, /*goal=*/false);
    }
    d_.joints.push_back(info);
    return name;
  }

  // Is v open: at or beyond the open threshold, within a move_joint's default tolerance (a joint
  // opened by a step stops within its tolerance of the value asked for).
  static bool CountsOpen(const JointInfo& j, double v) {
    const double direction = j.open_threshold >= j.closed ? 1.0 : -1.0;
    return direction * (v - j.open_threshold) >= -kDefaultJointTolerance;
  }

  // The level of value v, adding a level when it is neither closed nor open. An open start value
  // or goal value becomes the first (a goal's: the only) opening candidate.
  static int LevelOf(JointInfo* j, double v, bool goal) {
    if (std::abs(v - j->closed) <= kDefaultJointTolerance) return 0;
    if (CountsOpen(*j, v)) {
      if (goal) {
        j->open_candidates = {v};
      } else {
        j->open_candidates.insert(j->open_candidates.begin(), v);
      }
      return j->open_level;
    }
    return AddLevel(j, v);
  }

  // The level of exactly v beside closed and open, adding it when new.
  static int AddLevel(JointInfo* j, double v) {
    for (std::size_t l = 2; l < j->level_values.size(); ++l) {
      if (std::abs(j->level_values[l] - v) <= 1e-9) return static_cast<int>(l);
    }
    j->level_values.push_back(v);
    return static_cast<int>(j->level_values.size()) - 1;
  }

  static std::string DefaultHandle(const Model& model, int joint) {
    for (int l = 0; l < model.num_links(); ++l) {
      const std::vector<int>& supporting = model.supporting_joints(l);
      if (std::find(supporting.begin(), supporting.end(), joint) == supporting.end()) continue;
      if (model.link(l).name.find("handle") != std::string::npos) return model.link(l).name;
    }
    return model.link(model.joint(joint).child_link).name;
  }

  // The place `object` is in or on in `world` (the places' poses are those of d_.start), adding
  // it when new.
  std::string InitialPlace(int object, const WorldState& world) {
    const Eigen::Vector3d p_WO = ObjectRootPose(world, object).translation();
    for (const PlaceInfo& p : d_.places) {
      if (p.link < 0) continue;
      const Link& link = ModelOf(p.object).link(p.link);
      const Eigen::AlignedBox3d box = LinkBox_L(link);
      if (box.isEmpty()) continue;
      const Eigen::Vector3d p_LO = kin_[p.object].X_WL[p.link].inverse() * p_WO;
      const double floor = RestHeight_L(link);
      if (p_LO.x() >= box.min().x() - kFootprintMargin &&
          p_LO.x() <= box.max().x() + kFootprintMargin &&
          p_LO.y() >= box.min().y() - kFootprintMargin &&
          p_LO.y() <= box.max().y() + kFootprintMargin && p_LO.z() >= floor - kSupportBelow &&
          p_LO.z() <= floor + p.height) {
        return p.name;
      }
    }
    // A surface: the highest top just below the root.
    int best = -1;
    double best_top = -std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < task_.scene.size(); ++i) {
      if (static_cast<int>(i) == object || IsFree(task_.scene[i], ModelOf(static_cast<int>(i))))
        continue;
      const Eigen::AlignedBox3d box = ObjectBox_W(d_.start, static_cast<int>(i));
      if (box.isEmpty()) continue;
      const double top = box.max().z();
      if (p_WO.x() >= box.min().x() && p_WO.x() <= box.max().x() && p_WO.y() >= box.min().y() &&
          p_WO.y() <= box.max().y() && p_WO.z() >= top - kSupportBelow &&
          p_WO.z() <= top + kSupportAbove && top > best_top) {
        best = static_cast<int>(i);
        best_top = top;
      }
    }
    if (best >= 0) {
      AddSurface(best);
      return task_.scene[best].name;
    }
    const std::string own = "start(" + task_.scene[object].name + ")";
    if (HasPlace(own)) return own;
    PlaceInfo place;
    place.name = own;
    place.object = object;
    only_object_[own] = task_.scene[object].name;
    d_.places.push_back(place);
    return own;
  }

 public:
  // The height of the resting surface in the link frame: the frame's own z = 0 plane when the top
  // of one of its collision shapes is there (the bundled containers put their frame on their floor,
  // under walls that reach higher), else the top of the link's collision box.
  static double RestHeight_L(const Link& link) {
    for (const Shape& shape : link.collisions) {
      const Eigen::AlignedBox3d box = TransformedBox(GeometryBox_G(shape.geometry), shape.X_LG);
      if (!box.isEmpty() && std::abs(box.max().z()) <= 1e-3) return 0.0;
    }
    const Eigen::AlignedBox3d box = LinkBox_L(link);
    return box.isEmpty() ? 0.0 : box.max().z();
  }

 private:
  void Goals() {
    GoalDomain& domain = d_.domain;
    int base_count = 0;
    for (const GoalFact& g : task_.goals) {
      symbolic::GoalFact fact;
      switch (g.kind) {
        case GoalFact::Kind::kInside:
        case GoalFact::Kind::kOn: {
          fact.kind = symbolic::GoalFact::Kind::kIn;
          fact.subject = g.object;
          fact.place = g.kind == GoalFact::Kind::kInside ? g.target_object + "/" + g.target_link
                                                         : g.target_object;
          if (!IsFree(task_.scene[Index(g.object)], ModelOf(Index(g.object)))) {
            throw std::invalid_argument(
                "\"" + g.object +
                "\" is not a movable object without joints, so it cannot be put anywhere");
          }
          d_.goal_place[g.object] = fact.place;
          domain.goal_names.push_back("in(" + fact.subject + ", " + fact.place + ")");
          break;
        }
        case GoalFact::Kind::kHeld:
          fact.kind = symbolic::GoalFact::Kind::kHeld;
          fact.subject = g.object;
          if (!IsFree(task_.scene[Index(g.object)], ModelOf(Index(g.object)))) {
            throw std::invalid_argument(
                "\"" + g.object +
                "\" is not a movable object without joints, so it cannot be held at the end");
          }
          domain.goal_names.push_back("held(" + g.object + ")");
          break;
        case GoalFact::Kind::kJoint: {
          const int object = Index(g.object);
          const std::string name = AddJoint(object, g.joint, ContainerFor(object, g.joint));
          JointInfo& j = FindJointInfo(&d_, name);
          fact.kind = symbolic::GoalFact::Kind::kJoint;
          fact.subject = name;
          fact.level = LevelOf(&j, g.value, /*goal=*/true);
          domain.goal_names.push_back("joint(" + name + ", " + Number(g.value) + ")");
          break;
        }
        case GoalFact::Kind::kAt: {
          const std::string name = "goal_base_" + std::to_string(base_count++);
          d_.domain.spec.base_poses.push_back(name);
          d_.base_poses[name] = g.X_WB;
          fact.kind = symbolic::GoalFact::Kind::kAt;
          fact.subject = name;
          domain.goal_names.push_back("at(base " + Vector(g.X_WB.translation()) + ")");
          break;
        }
      }
      domain.goal.push_back(fact);
    }
    // The robot lets go at the end unless it is to hold something.
    const bool holds = std::any_of(task_.goals.begin(), task_.goals.end(), [](const GoalFact& g) {
      return g.kind == GoalFact::Kind::kHeld;
    });
    if (!holds) {
      symbolic::GoalFact empty;
      empty.kind = symbolic::GoalFact::Kind::kHandEmpty;
      domain.goal.push_back(empty);
      domain.goal_names.push_back("hand_empty");
    }
  }

  // The annotation of a container that `joint` closes, for its handle and values; a default one.
  ContainerSpec ContainerFor(int object, const std::string& joint) const {
    for (const ContainerSpec& c : task_.scene[object].containers) {
      if (c.joint == joint || (c.joint.empty() && ModelOf(object).num_positions() == 1)) return c;
    }
    return ContainerSpec{};
  }

  const Task& task_;
  const WorldState* world_ = nullptr;
  Derived d_;
  std::vector<KinematicsData> kin_;
  std::map<std::string, int> capacity_;
  std::map<std::string, std::string> only_object_;
  std::map<std::string, int> initial_level_;
};

// Chooses place poses and opening values while a symbolic plan is turned into steps, and moves
// on to the next candidate when the motion planner rejects one.
class Bindings {
 public:
  Bindings(const Task& task, Derived* derived) : task_(task), d_(derived) {}

  // The steps of `plan`, one per action; `facts` gets each step's fact (for the attempt's record).
  std::vector<Step> Steps(const symbolic::GroundedProblem& ground, const std::vector<int>& plan,
                          std::vector<std::string>* facts) {
    std::vector<Step> steps;
    facts->clear();
    joint_value_.clear();
    for (const JointInfo& j : d_->joints) {
      joint_value_[j.name] =
          d_->start.objects[j.object].q[ModelOf(j.object).joint(j.joint).q_index];
    }
    for (int a : plan) {
      const GroundAction& action = ground.actions[a];
      switch (action.kind) {
        case GroundAction::Kind::kGrasp: {
          const JointInfo& j = Joint(action.joint);
          PickStep step;
          step.object = task_.scene[j.object].name;
          step.link = j.handle;
          step.X_LE = j.X_HE;
          steps.emplace_back(step);
          facts->push_back("holding(" + j.name + ")");
          break;
        }
        case GroundAction::Kind::kMoveJoint: {
          const JointInfo& j = Joint(action.joint);
          MoveJointStep step;
          step.object = task_.scene[j.object].name;
          step.joint = ModelOf(j.object).joint(j.joint).name;
          step.to =
              action.to_level == j.open_level ? OpenValue(j) : j.level_values[action.to_level];
          joint_value_[j.name] = step.to;
          steps.emplace_back(step);
          facts->push_back("joint(" + j.name + ", " +
                           (action.to_level == j.open_level ? "open" : Number(step.to)) + ") at " +
                           Number(step.to));
          break;
        }
        case GroundAction::Kind::kRelease:
          steps.emplace_back(ReleaseStep{});
          facts->push_back("hand_empty after releasing " + action.joint);
          break;
        case GroundAction::Kind::kPick: {
          PickStep step;
          step.object = action.object;
          const Model& model = ModelOf(d_->start.FindObject(action.object));
          step.link = model.link(model.root_link()).name;
          steps.emplace_back(step);
          const PlaceInfo& from = FindPlace(*d_, action.place);
          std::string fact = "held(" + action.object + ") from " + action.place;
          if (!from.joint.empty())
            fact += " with " + from.joint + " at " + Number(joint_value_[from.joint]);
          facts->push_back(fact);
          break;
        }
        case GroundAction::Kind::kPlace: {
          const PlaceInfo& to = FindPlace(*d_, action.place);
          PlaceStep step = Place(action.object, to);
          steps.emplace_back(step);
          facts->push_back("in(" + action.object + ", " + action.place + ") at " +
                           Vector(step.X_WO.translation()));
          break;
        }
        case GroundAction::Kind::kGoto: {
          GotoStep step;
          step.X_WB = d_->base_poses.at(action.base);
          steps.emplace_back(step);
          facts->push_back("at(base " + Vector(step.X_WB->translation()) + ")");
          break;
        }
      }
    }
    return steps;
  }

  // After step `index` of `plan` failed: moves to the next candidate value, or returns the name
  // of the symbolic action to forbid.
  std::optional<std::string> Next(const symbolic::GroundedProblem& ground,
                                  const std::vector<int>& plan, int index) {
    const GroundAction& action = ground.actions[plan[index]];
    const std::string name = symbolic::ActionName(d_->domain.spec, action);
    switch (action.kind) {
      case GroundAction::Kind::kPlace: {
        const std::string key = action.object + "@" + action.place;
        if (++place_index_[key] < PlaceCandidates(action.object, FindPlace(*d_, action.place)))
          return std::nullopt;
        place_index_[key] = 0;
        const PlaceInfo& to = FindPlace(*d_, action.place);
        if (!to.joint.empty() && AdvanceOpening(to.joint)) return std::nullopt;
        return name;
      }
      case GroundAction::Kind::kPick: {
        const PlaceInfo& from = FindPlace(*d_, action.place);
        if (!from.joint.empty() && AdvanceOpening(from.joint)) return std::nullopt;
        return name;
      }
      case GroundAction::Kind::kMoveJoint: {
        const JointInfo& j = Joint(action.joint);
        if (action.to_level == j.open_level && AdvanceOpening(j.name)) return std::nullopt;
        return name;
      }
      default:
        return name;
    }
  }

 private:
  const Model& ModelOf(int object) const { return *d_->start.objects[object].model; }
  const JointInfo& Joint(const std::string& name) const {
    for (const JointInfo& j : d_->joints) {
      if (j.name == name) return j;
    }
    throw std::logic_error("no joint " + name);
  }
  double OpenValue(const JointInfo& j) {
    const int k = opening_index_[j.name];
    return j.open_candidates[static_cast<std::size_t>(k) % j.open_candidates.size()];
  }
  bool AdvanceOpening(const std::string& joint) {
    const JointInfo& j = Joint(joint);
    if (opening_index_[joint] + 1 >= static_cast<int>(j.open_candidates.size())) return false;
    ++opening_index_[joint];
    return true;
  }

  const PlaceHint* Hint(const std::string& object, const PlaceInfo& place) const {
    const auto goal = d_->goal_place.find(object);
    if (goal == d_->goal_place.end() || goal->second != place.name) return nullptr;
    for (const PlaceHint& h : task_.places) {
      if (h.object == object) return &h;
    }
    return nullptr;
  }

  int PlaceCandidates(const std::string& object, const PlaceInfo& place) const {
    const PlaceHint* hint = Hint(object, place);
    return hint != nullptr && hint->X_WO ? 1 : kPlaceSamples;
  }

  // The place step of `object` onto `place`, with the current candidate pose.
  PlaceStep Place(const std::string& object, const PlaceInfo& place) {
    PlaceStep step;
    step.object = object;
    const int o = d_->start.FindObject(object);
    const PlaceHint* hint = Hint(object, place);
    const int k = place_index_[object + "@" + place.name];
    if (place.link >= 0) {
      step.into_object = task_.scene[place.object].name;
      step.into_link = ModelOf(place.object).link(place.link).name;
    }
    // The object's orientation at the task's start, resting on its lowest point (not the one it
    // has now: a held object hangs tilted in the hand).
    const Eigen::Isometry3d X_WO_start = ObjectRootPose(d_->start, o);
    const Eigen::Isometry3d X_WO_task = ObjectRootPose(d_->task_start, o);
    Eigen::AlignedBox3d box_O;
    const Model& model = ModelOf(o);
    for (int l = 0; l < model.num_links(); ++l) box_O.extend(LinkBox_L(model.link(l)));
    if (box_O.isEmpty()) box_O.extend(Eigen::Vector3d::Zero());
    const Eigen::Matrix3d R_WO = X_WO_task.rotation();
    const Eigen::AlignedBox3d box_rotated = TransformedBox(box_O, Eigen::Isometry3d(R_WO));
    const double rest = -box_rotated.min().z() + kRestClearance;
    const Eigen::Vector2d half_xy(
        std::max(std::abs(box_rotated.min().x()), std::abs(box_rotated.max().x())),
        std::max(std::abs(box_rotated.min().y()), std::abs(box_rotated.max().y())));
    std::mt19937 rng(task_.planner.seed + static_cast<std::uint32_t>(
                                              std::hash<std::string>{}(object + "@" + place.name)));
    auto sample_in = [&](const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, int index) {
      Eigen::Vector2d xy = 0.5 * (lo + hi);
      std::uniform_real_distribution<double> u(0.0, 1.0);
      for (int i = 0; i < index; ++i)
        xy = Eigen::Vector2d(lo.x() + u(rng) * (hi.x() - lo.x()),
                             lo.y() + u(rng) * (hi.y() - lo.y()));
      return xy;
    };
    // A footprint position on a box (its xy extent less the object's and a margin): sample k.
    auto sample_on = [&](const Eigen::AlignedBox3d& box) {
      const Eigen::Vector2d margin = half_xy + Eigen::Vector2d::Constant(kFootprintMargin);
      Eigen::Vector2d lo = box.min().head<2>() + margin;
      Eigen::Vector2d hi = box.max().head<2>() - margin;
      if ((hi - lo).minCoeff() < 0) lo = hi = 0.5 * (box.min().head<2>() + box.max().head<2>());
      return sample_in(lo, hi, k);
    };
    if (hint != nullptr) {
      step.tolerance = hint->tolerance;
      step.straight = hint->straight;
    }
    if (hint != nullptr && hint->X_WO) {
      step.X_WO = *hint->X_WO;
      return step;
    }
    if (hint != nullptr && hint->region_min_W) {
      const Eigen::Vector3d lo = *hint->region_min_W;
      const Eigen::Vector3d hi = *hint->region_max_W;
      const Eigen::Vector2d xy = sample_in(lo.head<2>(), hi.head<2>(), k);
      std::uniform_real_distribution<double> u(0.0, 1.0);
      const double z = k == 0 ? 0.5 * (lo.z() + hi.z()) : lo.z() + u(rng) * (hi.z() - lo.z());
      step.X_WO = Eigen::Isometry3d(R_WO);
      step.X_WO.translation() = Eigen::Vector3d(xy.x(), xy.y(), z);
      return step;
    }
    if (place.link >= 0) {
      // On the container link's floor, at the joint values the plan has reached.
      WorldState world = d_->start;
      for (const JointInfo& j : d_->joints) {
        if (j.object == place.object)
          world.objects[j.object].q[ModelOf(j.object).joint(j.joint).q_index] =
              joint_value_[j.name];
      }
      KinematicsData kin = MakeKinematicsData(ModelOf(place.object));
      CalcObjectLinkPoses(world, place.object, &kin);
      const Eigen::Vector2d xy = sample_on(LinkBox_L(ModelOf(place.object).link(place.link)));
      const Eigen::Vector3d p_LO(xy.x(), xy.y(),
                                 Deriver::RestHeight_L(ModelOf(place.object).link(place.link)));
      step.X_WO = Eigen::Isometry3d(R_WO);
      step.X_WO.translation() = kin.X_WL[place.link] * p_LO + Eigen::Vector3d(0, 0, rest);
      return step;
    }
    if (place.name.rfind("start(", 0) == 0) {
      // Back to where it started.
      step.X_WO = X_WO_start;
      return step;
    }
    // On top of a surface object (its world bounding box).
    const Eigen::AlignedBox3d box = ObjectBox_W(d_->start, place.object);
    const Eigen::Vector2d xy = sample_on(box);
    step.X_WO = Eigen::Isometry3d(R_WO);
    step.X_WO.translation() = Eigen::Vector3d(xy.x(), xy.y(), box.max().z() + rest);
    return step;
  }

  const Task& task_;
  Derived* d_;
  std::map<std::string, double> joint_value_;
  std::map<std::string, int> place_index_;
  std::map<std::string, int> opening_index_;
};

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

std::vector<std::string> FactNames(const symbolic::Problem& problem,
                                   const std::vector<symbolic::FactId>& facts) {
  std::vector<std::string> names;
  for (symbolic::FactId f : facts) names.push_back(problem.facts[f]);
  return names;
}

}  // namespace

GoalDomain DeriveGoalDomain(const Task& task) { return Deriver(task, nullptr).Run().domain; }

namespace {

// PlanGoalTask (world null) and PlanGoalTaskFrom.
PlanResult PlanGoals(const Task& task, const WorldState* world, const PlanningContext& context) {
  const Clock::time_point start = Clock::now();
  PlanResult result;
  GoalPlanning planning;
  planning.search = task.planner.symbolic_search;
  Derived derived;
  symbolic::GroundedProblem ground;
  try {
    derived = Deriver(task, world).Run();
    ground = symbolic::Ground(derived.domain.spec, derived.domain.goal);
  } catch (const std::exception& e) {
    result.status = PlanStatus::kInvalidTask;
    result.message = std::string("goals: ") + e.what();
    result.goal_planning = planning;
    return result;
  }
  planning.initial_facts = FactNames(ground.problem, ground.problem.init);
  planning.goal_facts = FactNames(ground.problem, ground.problem.goal);
  Bindings bindings(task, &derived);
  symbolic::SearchOptions search;
  search.mode = task.planner.symbolic_search == "breadth_first"
                    ? symbolic::SearchMode::kBreadthFirst
                    : symbolic::SearchMode::kGreedy;
  bool planned = false;
  for (int attempt = 0; attempt < task.planner.goal_attempts; ++attempt) {
    if (context.cancel != nullptr && context.cancel->load()) {
      result.status = PlanStatus::kCancelled;
      result.message = "cancelled";
      break;
    }
    const double remaining = task.planner.time_limit_s - SecondsSince(start);
    if (remaining <= 0.0) {
      result.status = PlanStatus::kTimeout;
      result.message = "the time limit of " + Number(task.planner.time_limit_s) +
                       " s ran out after " + std::to_string(attempt) + " symbolic plans";
      break;
    }
    const Clock::time_point symbolic_start = Clock::now();
    const symbolic::SearchResult found = symbolic::Search(ground.problem, search);
    planning.symbolic_time_s += SecondsSince(symbolic_start);
    if (found.status != symbolic::SearchStatus::kSolved) {
      planning.unreachable = found.message;
      result.status = PlanStatus::kInfeasible;
      result.message =
          (attempt == 0 ? std::string()
                        : "after " + std::to_string(attempt) + " rejected symbolic plans, ") +
          found.message;
      break;
    }
    GoalAttempt record;
    for (int a : found.plan) record.actions.push_back(ground.problem.actions[a].name);
    std::vector<std::string> facts;
    record.steps = bindings.Steps(ground, found.plan, &facts);
    Task steps_task = task;
    steps_task.goals.clear();
    steps_task.places.clear();
    steps_task.steps = record.steps;
    steps_task.planner.time_limit_s = remaining;
    PlanResult plan = world != nullptr ? PlanTaskFrom(steps_task, *world, context)
                                       : PlanTask(steps_task, context);
    planning.steps = record.steps;
    if (plan.status == PlanStatus::kSuccess) {
      record.accepted = true;
      planning.attempts.push_back(std::move(record));
      result = std::move(plan);
      planned = true;
      break;
    }
    record.failed_step = plan.failed_step;
    record.reason = plan.message;
    if (plan.failed_step >= 0 && plan.failed_step < static_cast<int>(facts.size())) {
      record.failed_fact = facts[plan.failed_step];
    }
    planning.attempts.push_back(std::move(record));
    result = std::move(plan);
    const bool retry = result.failed_step >= 0 && result.status != PlanStatus::kTimeout &&
                       result.status != PlanStatus::kCancelled &&
                       result.status != PlanStatus::kInvalidTask;
    if (!retry) break;
    // A step that cannot start was left in a bad state by the one before it: that one's values
    // (its place pose, the opening) are changed, or it is forbidden.
    const int blamed = result.status == PlanStatus::kInvalidStart && result.failed_step > 0
                           ? result.failed_step - 1
                           : result.failed_step;
    if (blamed != result.failed_step && blamed < static_cast<int>(facts.size())) {
      planning.attempts.back().failed_fact = facts[blamed] + " (leaves step " +
                                             std::to_string(result.failed_step) +
                                             " no valid start)";
    }
    if (const std::optional<std::string> forbid = bindings.Next(ground, found.plan, blamed)) {
      const auto it = ground.by_name.find(*forbid);
      if (it != ground.by_name.end()) {
        search.forbidden_actions.insert(search.forbidden_actions.end(), it->second.begin(),
                                        it->second.end());
      }
    }
    if (attempt + 1 == task.planner.goal_attempts) {
      result.message = "no symbolic plan of the " + std::to_string(task.planner.goal_attempts) +
                       " tried could be motion-planned; the last: " + result.message;
    }
  }
  if (!planned && result.status == PlanStatus::kSuccess) {
    result.status = PlanStatus::kInfeasible;
    result.message = "no symbolic plan was tried";
  }
  if (!planned && planning.attempts.empty()) result.steps.clear();
  result.planning_time_s = SecondsSince(start);
  result.goal_planning = std::move(planning);
  return result;
}

}  // namespace

PlanResult PlanGoalTask(const Task& task, const PlanningContext& context) {
  return PlanGoals(task, nullptr, context);
}

PlanResult PlanGoalTaskFrom(const Task& task, const WorldState& world,
                            const PlanningContext& context) {
  return PlanGoals(task, &world, context);
}

}  // namespace uamp::planner
