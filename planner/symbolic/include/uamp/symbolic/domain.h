#pragma once

/// @file
/// The manipulation domain of an aerial manipulator with one gripper, grounded into a STRIPS
/// problem (strips.h).
///
/// Things: free objects (can be carried), places (a container link or a surface an object can be
/// in or on), joints of articulated objects (each with a handle link and discrete levels, e.g.
/// "closed", "open", "1.2"), and base poses (the "start" and the goal poses of `at` goals).
///
/// Facts:
///   hand_empty                    the gripper holds nothing
///   held(o)                       free object o is in the gripper
///   holding(j)                    the handle of joint j is in the gripper
///   in(o, p)                      o is inside (or on) place p
///   joint(j, l)                   joint j is at level l
///   count(p, k)                   place p holds k objects (only places with a capacity)
///   at(b)                         the base is at pose b, kept only until the next manipulation
///
/// Actions (each one step of the task document, except `place`, which includes its release):
///   pick(o, p)        pre: hand_empty, in(o, p), p reachable       add: held(o)
///                     del: hand_empty, in(o, p), at(*)             (count(p, k) → count(p, k−1))
///   place(o, p)       pre: held(o), p reachable, count(p, k<cap)   add: in(o, p), hand_empty
///                     del: held(o), at(*)                          (count(p, k) → count(p, k+1))
///   grasp(j)          pre: hand_empty                              add: holding(j)
///                     del: hand_empty, at(*)                       (the task's pick of j's handle)
///   move_joint(j, a, b)  pre: holding(j), joint(j, a)              add: joint(j, b)
///                     del: joint(j, a), at(*)
///   release(j)        pre: holding(j)                              add: hand_empty
///                     del: holding(j), at(*)
///   goto(b)           pre: —                                       add: at(b)   del: at(others)
/// "p reachable": p has no closing joint, or its joint is at the joint's open level. So a closed
/// container's inside is unreachable, a joint moves only while its handle is held, and the robot
/// holds one thing at a time. A place with a capacity that is full must be emptied first (an
/// object in the way is moved). Every manipulation moves the base, so `at` goals are met by a
/// final goto.

#include <map>
#include <string>
#include <vector>

#include "uamp/symbolic/strips.h"

namespace uamp::symbolic {

struct PlaceSpec {
  std::string name;  ///< Unique among places, e.g. "cabinet/shelf" or "table".
  /// Objects it can hold at once, >= 1; 0: unlimited.
  int capacity = 0;
  /// The joint that closes it (a JointSpec name), or empty: always reachable.
  std::string closed_by;
  /// Only this object may be placed here (the start place of an object that is on nothing
  /// known); empty: any object.
  std::string only_object;
};

struct JointSpec {
  std::string name;  ///< Unique among joints, e.g. "cabinet/door_hinge".
  /// Discrete levels the joint can be moved to; at least one.
  std::vector<std::string> levels;
  /// The level at which the places it closes are reachable, or -1 (it closes nothing).
  int open_level = -1;
};

struct DomainSpec {
  std::vector<std::string> objects;  ///< Free objects; unique names.
  std::vector<PlaceSpec> places;
  std::vector<JointSpec> joints;
  /// Base poses by name; the first is the start pose (the base is there initially).
  std::vector<std::string> base_poses = {"start"};
  /// Initial place of every object (a PlaceSpec name), or "held" for the one held object.
  std::map<std::string, std::string> object_place;
  /// Initial level index of every joint.
  std::map<std::string, int> joint_level;
  /// The joint whose handle is held initially, or empty.
  std::string holding;
};

/// One goal fact.
struct GoalFact {
  enum class Kind { kIn, kHeld, kJoint, kAt, kHandEmpty };
  Kind kind = Kind::kIn;
  std::string subject;  ///< kIn, kHeld: the object; kJoint: the joint; kAt: the base pose.
  std::string place;    ///< kIn: the place.
  int level = 0;        ///< kJoint: the level index.
};

/// One grounded action, with its parameters (for turning it into a task step).
struct GroundAction {
  enum class Kind { kPick, kPlace, kGrasp, kMoveJoint, kRelease, kGoto };
  Kind kind = Kind::kPick;
  std::string object;   ///< kPick, kPlace.
  std::string place;    ///< kPick (from), kPlace (to).
  std::string joint;    ///< kGrasp, kMoveJoint, kRelease.
  int from_level = -1;  ///< kMoveJoint.
  int to_level = -1;    ///< kMoveJoint.
  std::string base;     ///< kGoto.
};

struct GroundedProblem {
  Problem problem;
  /// Parallel to problem.actions.
  std::vector<GroundAction> actions;
  /// problem.actions indices by action name without the count parameter ("place(toy, shelf)"):
  /// all groundings of one symbolic action, to forbid together.
  std::map<std::string, std::vector<int>> by_name;
};

/// Grounds the domain with the goal. Throws std::invalid_argument naming the offending entry
/// when a name is unknown or repeated, an object has no initial place, a capacity is exceeded
/// initially, a level is out of range, or more than one thing is held.
GroundedProblem Ground(const DomainSpec& domain, const std::vector<GoalFact>& goal);

/// The name of a grounded action as Ground gives it, e.g. "pick(toy, table)",
/// "move_joint(cabinet/door_hinge, closed, open)".
std::string ActionName(const DomainSpec& domain, const GroundAction& action);

/// A PDDL (STRIPS, :typing) rendering of the domain above, and of `domain` with `goal` as a
/// problem, for cross-checking with an external planner. Names are sanitised to PDDL symbols
/// ('/' and other punctuation become '_').
std::string PddlDomain();
std::string PddlProblem(const DomainSpec& domain, const std::vector<GoalFact>& goal);

}  // namespace uamp::symbolic
