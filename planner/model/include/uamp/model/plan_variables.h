#pragma once

/// @file
/// Where the variables of a step's trajectory go (plan.h's convention): the six virtual base
/// joints base_x … base_yaw to the base configuration [x y z roll pitch yaw] (vkc.h), a robot
/// joint's name to its entry of the robot's q, "<object>/<joint>" to the entry of that object's q
/// (the object's own sign convention). The planner's consumers (the simulator, the controllers'
/// references, the report's replay) read trajectories through this one map.
///
/// Build a map once per trajectory, at set-up: construction allocates, Find() and the accessors do
/// not, Apply() does not. Immutable after construction; share freely between threads.

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "uamp/model/model.h"
#include "uamp/model/world.h"

namespace uamp::planner {

/// The target of one trajectory variable.
struct PlanVariable {
  enum class Kind {
    kBase,    ///< One of kVirtualBaseJointNames.
    kRobot,   ///< A name without '/': a robot joint.
    kObject,  ///< "<object>/<joint>": a joint of a scene object.
  };
  Kind kind = Kind::kBase;
  /// kObject: index of the object in the objects the map was made for; -1 when there is no such
  /// object or the map was made from names alone.
  int object = -1;
  /// kBase: 0 … 5 (kVirtualBaseJointNames order). kRobot, kObject: the joint's q index in the
  /// robot's or the object's model; -1 when it has none (see `problem`) or the map was made from
  /// names alone.
  int index = -1;
  /// Why a kRobot or kObject variable has no target (a sentence naming the variable); empty when it
  /// has one, and for every variable of a map made from names alone.
  std::string problem;
};

class PlanVariableMap {
 public:
  PlanVariableMap() = default;

  /// The map of `names` (a trajectory's variable names) by name alone: base variables get their
  /// index; robot and object variables are classified but not resolved (index -1). Enough for
  /// Find() and base_variables().
  explicit PlanVariableMap(std::vector<std::string> names);

  /// The map of `names` resolved against the robot model and the world's objects (WorldState's
  /// `objects`; their models, by name). Never throws for a name that resolves to nothing: that
  /// variable keeps index -1 and says why in `problem` (FirstUnresolved()).
  PlanVariableMap(std::vector<std::string> names, const Model& robot,
                  const std::vector<ObjectState>& objects);

  int num_variables() const { return static_cast<int>(names_.size()); }
  const std::vector<std::string>& names() const { return names_; }
  const std::vector<PlanVariable>& variables() const { return variables_; }

  /// Index of the first variable named `name`, or -1.
  int Find(const std::string& name) const;

  /// Variable indices of base_x … base_yaw (kVirtualBaseJointNames order), -1 for one the
  /// trajectory does not have.
  const std::array<int, 6>& base_variables() const { return base_variables_; }

  /// Index of the first kRobot or kObject variable with a non-empty `problem`, or -1.
  int FirstUnresolved() const;

  /// Writes the values `x` (num_variables() entries, trajectory order) to their targets: base
  /// variables into `base` [x y z roll pitch yaw], robot variables into `robot_q` (the robot
  /// model's q order), object variables into `(*objects)[object].q`. A null pointer skips that
  /// kind; an unresolved variable is skipped. Aborts when x has the wrong size.
  void Apply(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Matrix<double, 6, 1>* base,
             Eigen::VectorXd* robot_q, std::vector<ObjectState>* objects) const;

 private:
  std::vector<std::string> names_;
  std::vector<PlanVariable> variables_;
  std::array<int, 6> base_variables_{-1, -1, -1, -1, -1, -1};
};

}  // namespace uamp::planner
