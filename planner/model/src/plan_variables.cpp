#include "uamp/model/plan_variables.h"

#include <utility>

#include "uamp/model/demand.h"
#include "uamp/model/vkc.h"

namespace uamp::planner {

PlanVariableMap::PlanVariableMap(std::vector<std::string> names) : names_(std::move(names)) {
  variables_.resize(names_.size());
  for (int i = 0; i < num_variables(); ++i) {
    const std::string& name = names_[i];
    PlanVariable& variable = variables_[i];
    variable.kind = name.find('/') == std::string::npos ? PlanVariable::Kind::kRobot
                                                        : PlanVariable::Kind::kObject;
    for (int b = 0; b < 6; ++b) {
      if (name == kVirtualBaseJointNames[b]) {
        variable.kind = PlanVariable::Kind::kBase;
        variable.index = b;
        if (base_variables_[b] < 0) base_variables_[b] = i;
        break;
      }
    }
  }
}

PlanVariableMap::PlanVariableMap(std::vector<std::string> names, const Model& robot,
                                 const std::vector<ObjectState>& objects)
    : PlanVariableMap(std::move(names)) {
  for (int i = 0; i < num_variables(); ++i) {
    const std::string& name = names_[i];
    PlanVariable& variable = variables_[i];
    if (variable.kind == PlanVariable::Kind::kRobot) {
      const auto j = robot.FindJoint(name);
      if (!j || robot.joint(*j).q_index < 0) {
        variable.problem = "the plan moves '" + name + "', which is no joint of the robot";
      } else {
        variable.index = robot.joint(*j).q_index;
      }
    } else if (variable.kind == PlanVariable::Kind::kObject) {
      const std::size_t slash = name.find('/');
      const std::string object_name = name.substr(0, slash);
      for (int o = 0; o < static_cast<int>(objects.size()); ++o) {
        if (objects[o].name == object_name) {
          variable.object = o;
          break;
        }
      }
      if (variable.object < 0) {
        variable.problem = "the plan moves '" + name + "' but the task has no object '" +
                           object_name + "'";
        continue;
      }
      const Model& model = *objects[variable.object].model;
      const auto j = model.FindJoint(name.substr(slash + 1));
      if (!j || model.joint(*j).q_index < 0) {
        variable.problem = "the plan moves '" + name + "', which is no joint of the object";
      } else {
        variable.index = model.joint(*j).q_index;
      }
    }
  }
}

int PlanVariableMap::Find(const std::string& name) const {
  for (int i = 0; i < num_variables(); ++i) {
    if (names_[i] == name) return i;
  }
  return -1;
}

int PlanVariableMap::FirstUnresolved() const {
  for (int i = 0; i < num_variables(); ++i) {
    if (!variables_[i].problem.empty()) return i;
  }
  return -1;
}

void PlanVariableMap::Apply(const Eigen::Ref<const Eigen::VectorXd>& x,
                            Eigen::Matrix<double, 6, 1>* base, Eigen::VectorXd* robot_q,
                            std::vector<ObjectState>* objects) const {
  UAMP_DEMAND(x.size() == num_variables(), "one value per plan variable");
  for (int i = 0; i < num_variables(); ++i) {
    const PlanVariable& v = variables_[i];
    if (v.index < 0) continue;
    switch (v.kind) {
      case PlanVariable::Kind::kBase:
        if (base) (*base)[v.index] = x[i];
        break;
      case PlanVariable::Kind::kRobot:
        if (robot_q) (*robot_q)[v.index] = x[i];
        break;
      case PlanVariable::Kind::kObject:
        if (objects) (*objects)[v.object].q[v.index] = x[i];
        break;
    }
  }
}

}  // namespace uamp::planner
