// The planned world over time, replayed from a plan's trajectories and events with the planner's
// own world-state operations (Grasp, Release), so a held object, an opened door and a toy placed on
// a shelf are where the planner had them.

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "scene.h"
#include "uamp/model/kinematics.h"
#include "uamp/model_io/urdf.h"
#include "uamp/model/world.h"
#include "uamp/report/report.h"

namespace uamp::report {
namespace {

using planner::GeometryType;
using planner::Model;

std::shared_ptr<const Model> SingleLinkModel(const planner::SceneObject& object) {
  planner::Link link;
  link.name = object.name;
  planner::Shape shape;
  shape.name = object.name;
  switch (object.kind) {
    case planner::ObjectKind::kBox:
      shape.geometry.type = GeometryType::kBox;
      shape.geometry.box_size = object.box_size;
      break;
    case planner::ObjectKind::kCylinder:
      shape.geometry.type = GeometryType::kCylinder;
      shape.geometry.radius = object.radius;
      shape.geometry.length = object.length;
      break;
    case planner::ObjectKind::kSphere:
      shape.geometry.type = GeometryType::kSphere;
      shape.geometry.radius = object.radius;
      break;
    case planner::ObjectKind::kMesh:
      shape.geometry.type = GeometryType::kMesh;
      shape.geometry.mesh_file = object.mesh_path;
      shape.geometry.mesh_scale = object.mesh_scale;
      if (object.mesh) {
        shape.geometry.mesh = object.mesh->mesh;
        shape.geometry.convex_pieces = object.mesh->convex_pieces;
      }
      break;
    case planner::ObjectKind::kUrdf:
      break;
  }
  link.visuals.push_back(shape);
  link.collisions.push_back(shape);
  auto model = std::make_shared<Model>(object.name);
  model->AddLink(std::move(link));
  model->Finalize();
  return model;
}

// Where one trajectory variable goes.
struct Target {
  enum class Kind { kBase, kRobot, kObject } kind = Kind::kBase;
  int object = -1;
  int index = -1;  // base 0..5, or a q index
};

struct State {
  planner::WorldState world;
  Eigen::Matrix<double, 6, 1> base = Eigen::Matrix<double, 6, 1>::Zero();
};

class Replayer {
 public:
  Replayer(const planner::Task& task, const planner::PlanResult& plan, double rate_hz)
      : task_(task), plan_(plan), rate_hz_(rate_hz), models_(LoadSceneModels(task)) {
    const Model& robot = *models_.robot.model;
    state_.world.X_W_base = task.start.X_WB;
    state_.base = planner::BaseConfigurationFromPose(task.start.X_WB);
    state_.world.robot_q = robot.HomePositions();
    for (const auto& [name, value] : task.start.joints) {
      const auto j = robot.FindJoint(name);
      if (!j || robot.joint(*j).q_index < 0) {
        throw std::invalid_argument("the robot has no joint '" + name + "' to start from");
      }
      state_.world.robot_q[robot.joint(*j).q_index] = value;
    }
    for (std::size_t i = 0; i < task.scene.size(); ++i) {
      const planner::SceneObject& object = task.scene[i];
      planner::ObjectState o;
      o.name = object.name;
      o.model = models_.objects[i];
      o.q = o.model->HomePositions();
      for (const auto& [name, value] : object.joints) {
        const auto j = o.model->FindJoint(name);
        if (j && o.model->joint(*j).q_index >= 0) o.q[o.model->joint(*j).q_index] = value;
      }
      o.X_P_root = object.X_WO;
      o.movable = object.movable;
      state_.world.objects.push_back(std::move(o));
    }
    robot_data_ = planner::MakeKinematicsData(robot);
    ee_link_ = *robot.FindLink(models_.robot.end_effector_link);
  }

  std::vector<PlannedFrame> Run() {
    if (plan_.steps.size() > task_.steps.size()) {
      throw std::invalid_argument("the plan has " + std::to_string(plan_.steps.size()) +
                                  " steps but the task only " + std::to_string(task_.steps.size()));
    }
    std::vector<PlannedFrame> frames;
    double offset = 0.0;
    for (std::size_t s = 0; s < plan_.steps.size(); ++s) {
      const planner::StepPlan& step = plan_.steps[s];
      if (!step.trajectory) continue;
      const planner::Trajectory& trajectory = *step.trajectory;
      const std::vector<Target> targets = Targets(step);
      std::vector<planner::StepEvent> events = step.events;
      std::stable_sort(events.begin(), events.end(),
                       [](const auto& a, const auto& b) { return a.time_s < b.time_s; });
      std::size_t next_event = 0;
      Eigen::VectorXd x(trajectory.num_variables()), xd(trajectory.num_variables()),
          xdd(trajectory.num_variables());
      const double duration = trajectory.duration();
      const int samples = static_cast<int>(std::floor(duration * rate_hz_ + 1e-9));
      std::vector<double> times;
      for (int k = 0; k <= samples; ++k) times.push_back(k / rate_hz_);
      if (duration - times.back() > 1e-9) times.push_back(duration);
      for (double t : times) {
        while (next_event < events.size() && events[next_event].time_s <= t + 1e-12) {
          trajectory.Evaluate(events[next_event].time_s, x, xd, xdd);
          Apply(targets, x);
          Event(events[next_event]);
          ++next_event;
        }
        trajectory.Evaluate(t, x, xd, xdd);
        Apply(targets, x);
        frames.push_back(Frame(offset + t, static_cast<int>(s)));
      }
      for (; next_event < events.size(); ++next_event) Event(events[next_event]);
      offset += duration;
    }
    if (frames.empty()) frames.push_back(Frame(0.0, 0));
    return frames;
  }

 private:
  std::vector<Target> Targets(const planner::StepPlan& step) const {
    const Model& robot = *models_.robot.model;
    std::vector<Target> targets;
    const std::vector<std::string>& names = step.trajectory->variable_names().empty()
                                                ? step.variable_names
                                                : step.trajectory->variable_names();
    if (static_cast<int>(names.size()) != step.trajectory->num_variables()) {
      throw std::invalid_argument("step '" + step.action + "' names " +
                                  std::to_string(names.size()) + " variables for a trajectory of " +
                                  std::to_string(step.trajectory->num_variables()));
    }
    for (const std::string& name : names) {
      Target target;
      const auto base = std::find(planner::kVirtualBaseJointNames.begin(),
                                  planner::kVirtualBaseJointNames.end(), name);
      if (base != planner::kVirtualBaseJointNames.end()) {
        target.kind = Target::Kind::kBase;
        target.index = static_cast<int>(base - planner::kVirtualBaseJointNames.begin());
      } else if (const auto slash = name.find('/'); slash != std::string::npos) {
        target.kind = Target::Kind::kObject;
        target.object = state_.world.FindObject(name.substr(0, slash));
        if (target.object < 0) {
          throw std::invalid_argument("the plan moves '" + name + "' but the task has no object '" +
                                      name.substr(0, slash) + "'");
        }
        const Model& m = *state_.world.objects[target.object].model;
        const auto j = m.FindJoint(name.substr(slash + 1));
        if (!j || m.joint(*j).q_index < 0) {
          throw std::invalid_argument("the plan moves '" + name +
                                      "', which is no joint of the object");
        }
        target.index = m.joint(*j).q_index;
      } else {
        target.kind = Target::Kind::kRobot;
        const auto j = robot.FindJoint(name);
        if (!j || robot.joint(*j).q_index < 0) {
          throw std::invalid_argument("the plan moves '" + name +
                                      "', which is no joint of the robot");
        }
        target.index = robot.joint(*j).q_index;
      }
      targets.push_back(target);
    }
    return targets;
  }

  // Sets the world to the trajectory's values x and carries the rigidly held objects along.
  void Apply(const std::vector<Target>& targets, const Eigen::VectorXd& x) {
    for (std::size_t i = 0; i < targets.size(); ++i) {
      const Target& t = targets[i];
      switch (t.kind) {
        case Target::Kind::kBase:
          state_.base[t.index] = x[static_cast<Eigen::Index>(i)];
          break;
        case Target::Kind::kRobot:
          state_.world.robot_q[t.index] = x[static_cast<Eigen::Index>(i)];
          break;
        case Target::Kind::kObject:
          state_.world.objects[t.object].q[t.index] = x[static_cast<Eigen::Index>(i)];
          break;
      }
    }
    state_.world.X_W_base = planner::PoseFromBaseConfiguration(state_.base);
    planner::CalcForwardKinematics(*models_.robot.model, state_.world.X_W_base,
                                   state_.world.robot_q, &robot_data_);
    Eigen::Isometry3d X_W_tip = robot_data_.X_WL[ee_link_];
    for (const planner::HeldObject& h : state_.world.held) {
      planner::ObjectState& o = state_.world.objects[h.object];
      planner::KinematicsData data = planner::MakeKinematicsData(*o.model);
      planner::CalcForwardKinematics(*o.model, Eigen::Isometry3d::Identity(), o.q, &data);
      const Eigen::Isometry3d X_W_link = X_W_tip * h.X_TL;
      // Articulated objects keep their base where it stands (the closed chain); free ones are
      // carried by the hand.
      if (RigidlyHeld(h)) o.X_P_root = X_W_link * data.X_WL[h.grasped_link].inverse();
      X_W_tip = X_W_link;
    }
  }

  bool RigidlyHeld(const planner::HeldObject& h) const {
    return state_.world.objects[h.object].model->num_positions() == 0;
  }

  void Event(const planner::StepEvent& event) {
    using Kind = planner::StepEvent::Kind;
    if (event.kind == Kind::kAttach) {
      const int object = state_.world.FindObject(event.object);
      if (object < 0)
        throw std::invalid_argument("the plan grasps an unknown object '" + event.object + "'");
      const auto link = state_.world.objects[object].model->FindLink(event.link);
      if (!link) {
        throw std::invalid_argument("the plan grasps '" + event.object + "/" + event.link +
                                    "', which is no link of the object");
      }
      if (!state_.world.IsHeld(object)) planner::Grasp(models_.robot, object, *link, &state_.world);
    } else if (event.kind == Kind::kDetach) {
      if (state_.world.held.empty()) return;
      int parent = -1;
      int parent_link = -1;
      if (const auto slash = event.link.find('/');
          !event.link.empty() && slash != std::string::npos) {
        parent = state_.world.FindObject(event.link.substr(0, slash));
        if (parent >= 0) {
          const Model& m = *state_.world.objects[parent].model;
          const std::string link_name = event.link.substr(slash + 1);
          const auto l =
              link_name.empty() ? std::optional<int>(m.root_link()) : m.FindLink(link_name);
          parent_link = l ? *l : m.root_link();
        }
      }
      planner::Release(parent, parent_link, &state_.world);
    }
  }

  PlannedFrame Frame(double time_s, int step) const {
    PlannedFrame f;
    f.time_s = time_s;
    f.step = step;
    f.base = state_.base;
    f.robot_q = state_.world.robot_q;
    for (int i = 0; i < static_cast<int>(state_.world.objects.size()); ++i) {
      f.object_q.push_back(state_.world.objects[i].q);
      f.X_W_object.push_back(planner::ObjectRootPose(state_.world, i));
      bool rigid = false;
      for (const planner::HeldObject& h : state_.world.held)
        rigid = rigid || (h.object == i && RigidlyHeld(h));
      f.held_rigidly.push_back(rigid);
    }
    return f;
  }

  const planner::Task& task_;
  const planner::PlanResult& plan_;
  double rate_hz_;
  SceneModels models_;
  State state_;
  planner::KinematicsData robot_data_;
  int ee_link_ = -1;
};

}  // namespace

SceneModels LoadSceneModels(const planner::Task& task) {
  SceneModels models;
  std::shared_ptr<const Model> robot = task.robot.model;
  planner::RobotDeclaration declaration{task.robot.end_effector, task.robot.gripper_joint,
                                        task.robot.arm_joints};
  if (!robot) {
    planner::UrdfImport imported = planner::LoadUrdfFile(task.robot.urdf_path);
    robot = imported.model;
    if (declaration.end_effector.empty()) declaration.end_effector = imported.robot.end_effector;
    if (declaration.gripper_joint.empty()) declaration.gripper_joint = imported.robot.gripper_joint;
    if (declaration.arm_joints.empty()) declaration.arm_joints = imported.robot.arm_joints;
  }
  if (declaration.end_effector.empty() || !robot->FindLink(declaration.end_effector)) {
    throw std::invalid_argument("the robot declares no end-effector link it has");
  }
  models.robot = planner::ChainRobot{robot, declaration.end_effector, declaration.gripper_joint,
                                     declaration.arm_joints};
  for (const planner::SceneObject& object : task.scene) {
    if (object.kind == planner::ObjectKind::kUrdf) {
      models.objects.push_back(object.model ? object.model
                                            : std::shared_ptr<const Model>(
                                                  planner::LoadUrdfFile(object.urdf_path).model));
    } else {
      models.objects.push_back(SingleLinkModel(object));
    }
  }
  return models;
}

std::vector<PlannedFrame> ReplayPlan(const planner::Task& task, const planner::PlanResult& plan,
                                     double rate_hz) {
  if (!(rate_hz >= 1.0 && rate_hz <= 240.0)) {
    throw std::invalid_argument("the replay rate must be within [1, 240] Hz, not " +
                                std::to_string(rate_hz));
  }
  return Replayer(task, plan, rate_hz).Run();
}

}  // namespace uamp::report
