// The planned world over time, replayed from a plan's trajectories and events with the planner's
// own world-state operations (Grasp, Release), so a held object, an opened door and a toy placed on
// a shelf are where the planner had them.

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "uamp/model/kinematics.h"
#include "uamp/model/plan_variables.h"
#include "uamp/model/world.h"
#include "uamp/model_io/scene.h"
#include "uamp/report/report.h"

namespace uamp::report {
namespace {

using planner::Model;

struct State {
  planner::WorldState world;
  Eigen::Matrix<double, 6, 1> base = Eigen::Matrix<double, 6, 1>::Zero();
};

class Replayer {
 public:
  Replayer(const planner::Task& task, const planner::PlanResult& plan, double rate_hz)
      : task_(task), plan_(plan), rate_hz_(rate_hz), scene_(planner::InstantiateScene(task)) {
    const Model& robot = *scene_.robot.model;
    const std::optional<int> ee_link = robot.FindLink(scene_.robot.end_effector_link);
    if (!ee_link) throw std::invalid_argument("the robot declares no end-effector link it has");
    state_.world = scene_.start;
    state_.base = planner::BaseConfigurationFromPose(task.start.X_WB);
    robot_data_ = planner::MakeKinematicsData(robot);
    ee_link_ = *ee_link;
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
      const planner::PlanVariableMap variables = Variables(step);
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
          Apply(variables, x);
          Event(events[next_event]);
          ++next_event;
        }
        trajectory.Evaluate(t, x, xd, xdd);
        Apply(variables, x);
        frames.push_back(Frame(offset + t, static_cast<int>(s)));
      }
      for (; next_event < events.size(); ++next_event) Event(events[next_event]);
      offset += duration;
    }
    if (frames.empty()) frames.push_back(Frame(0.0, 0));
    return frames;
  }

 private:
  planner::PlanVariableMap Variables(const planner::StepPlan& step) const {
    planner::PlanVariableMap variables = scene_.MapPlanVariables(step.trajectory->variable_names());
    if (variables.num_variables() != step.trajectory->num_variables()) {
      throw std::invalid_argument("step '" + step.action + "' names " +
                                  std::to_string(variables.num_variables()) +
                                  " variables for a trajectory of " +
                                  std::to_string(step.trajectory->num_variables()));
    }
    if (const int v = variables.FirstUnresolved(); v >= 0) {
      throw std::invalid_argument(variables.variables()[v].problem);
    }
    return variables;
  }

  // Sets the world to the trajectory's values x and carries the rigidly held objects along.
  void Apply(const planner::PlanVariableMap& variables, const Eigen::VectorXd& x) {
    variables.Apply(x, &state_.base, &state_.world.robot_q, &state_.world.objects);
    state_.world.X_W_base = planner::PoseFromBaseConfiguration(state_.base);
    planner::CalcForwardKinematics(*scene_.robot.model, state_.world.X_W_base,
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
      if (!state_.world.IsHeld(object)) planner::Grasp(scene_.robot, object, *link, &state_.world);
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
  planner::SceneInstance scene_;
  State state_;
  planner::KinematicsData robot_data_;
  int ee_link_ = -1;
};

}  // namespace

std::vector<PlannedFrame> ReplayPlan(const planner::Task& task, const planner::PlanResult& plan,
                                     double rate_hz) {
  if (!(rate_hz >= 1.0 && rate_hz <= 240.0)) {
    throw std::invalid_argument("the replay rate must be within [1, 240] Hz, not " +
                                std::to_string(rate_hz));
  }
  return Replayer(task, plan, rate_hz).Run();
}

}  // namespace uamp::report
