#include "uamp/exec/execute.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>

#include "uamp/model/kinematics.h"
#include "uamp/model/world.h"
#include "uamp/model_io/scene.h"
#include "uamp/planner/goal_planner.h"
#include "uamp/planner/task_planner.h"

namespace uamp::exec {

const char* ExecutionStatusName(ExecutionStatus status) {
  switch (status) {
    case ExecutionStatus::kSuccess:
      return "success";
    case ExecutionStatus::kFailed:
      return "failed";
    case ExecutionStatus::kPlanFailed:
      return "plan_failed";
    case ExecutionStatus::kCancelled:
      return "cancelled";
    case ExecutionStatus::kInvalidTask:
      return "invalid_task";
  }
  return "unknown";
}

void ValidateExecutionOptions(const ExecutionOptions& options) {
  if (options.max_replans_per_step < 0 || options.max_replans_per_step > kMaxReplansPerStep) {
    throw std::invalid_argument("max_replans_per_step must be in [0, " +
                                std::to_string(kMaxReplansPerStep) + "], got " +
                                std::to_string(options.max_replans_per_step));
  }
  if (!(options.replan_budget_s > 0.0) || !(options.replan_budget_s <= kMaxReplanBudget)) {
    throw std::invalid_argument("replan_budget_s must be in (0, " +
                                std::to_string(static_cast<int>(kMaxReplanBudget)) + "] s");
  }
}

namespace {

using Clock = std::chrono::steady_clock;

std::string Num(double value) {
  std::ostringstream s;
  s.precision(4);
  s << value;
  return s.str();
}

std::string Mm(double meters) { return Num(meters * 1000.0) + " mm"; }

// "pick(toy)", "move_joint(cabinet/door_hinge)", "release()", ...
std::string StepLabel(const planner::Step& step) {
  std::string label = planner::StepActionName(step);
  if (const auto* pick = std::get_if<planner::PickStep>(&step)) {
    label += "(" + pick->object + (pick->link != pick->object ? "/" + pick->link : "") + ")";
  } else if (const auto* place = std::get_if<planner::PlaceStep>(&step)) {
    label += "(" + place->object + ")";
  } else if (const auto* move = std::get_if<planner::MoveJointStep>(&step)) {
    label += "(" + move->object + "/" + move->joint + ")";
  } else {
    label += "()";
  }
  return label;
}

// The object a step needs in the hand at its start ("" when none).
std::string NeedsHeld(const planner::Step& step) {
  if (const auto* place = std::get_if<planner::PlaceStep>(&step)) return place->object;
  if (const auto* move = std::get_if<planner::MoveJointStep>(&step)) return move->object;
  return "";
}

// How far an object joint may be from the plan's value at a step's start [rad or m].
double StartTolerance(const planner::Joint& joint) {
  return joint.type == planner::JointType::kPrismatic ? kStartSlideTolerance : kStartJointTolerance;
}

// The differences between the expected world `expected` and the observation (empty: none).
std::string StartStateDifferences(const planner::WorldState& expected,
                                  const sim::WorldObservation& world) {
  std::vector<std::string> found;
  const std::string expected_held =
      expected.held.empty() ? "" : expected.objects[expected.held.back().object].name;
  const int n = static_cast<int>(std::min(expected.objects.size(), world.X_WO.size()));
  for (int i = 0; i < n; ++i) {
    const planner::ObjectState& object = expected.objects[i];
    const bool articulated = object.model->num_positions() > 0;
    if (!object.movable && !articulated) continue;
    // A held object goes where the hand goes (within the tracking error): the grasp is checked.
    const bool held = !expected_held.empty() && object.name == expected_held &&
                      world.held_object == expected_held;
    const Eigen::Isometry3d X_WO = planner::ObjectRootPose(expected, i);
    const double moved = (X_WO.translation() - world.X_WO[i].translation()).norm();
    const double turned =
        Eigen::AngleAxisd(X_WO.linear().transpose() * world.X_WO[i].linear()).angle();
    if (object.movable && !held &&
        (moved > kStartPositionTolerance || turned > kStartAngleTolerance)) {
      found.push_back("'" + object.name + "' is " + Mm(moved) + " and " + Num(turned) +
                      " rad from where the plan expects it");
    }
    const planner::Model& model = *object.model;
    for (int j = 0; j < model.num_joints(); ++j) {
      const planner::Joint& joint = model.joint(j);
      if (joint.type == planner::JointType::kFixed || joint.mimic) continue;
      const std::string name = object.name + "/" + joint.name;
      const auto it =
          std::find(world.object_joint_names.begin(), world.object_joint_names.end(), name);
      if (it == world.object_joint_names.end()) continue;
      const double measured = world.object_joint_values[it - world.object_joint_names.begin()];
      const double planned = object.q[joint.q_index];
      if (std::abs(measured - planned) > StartTolerance(joint)) {
        found.push_back("'" + name + "' is " + Num(measured) + ", the plan expects " +
                        Num(planned));
      }
    }
  }
  if (expected_held != world.held_object) {
    found.push_back("the hand holds " +
                    (world.held_object.empty() ? "nothing" : "'" + world.held_object + "'") +
                    ", the plan expects " +
                    (expected_held.empty() ? "nothing" : "'" + expected_held + "'"));
  }
  std::string text;
  for (const std::string& f : found) text += (text.empty() ? "" : "; ") + f;
  return text;
}

class Executor {
 public:
  Executor(const planner::Task& task, const ExecutionOptions& options,
           const ExecutionContext& context)
      : task_(task), options_(options), context_(context) {}

  ExecutionResult Run() {
    result_.options = options_;
    planner::PlanningContext planning;
    planning.cancel = context_.cancel;
    std::map<int, planner::WorldState> starts;
    planning.on_step_start = [&starts](int step, const planner::WorldState& world) {
      starts[step] = world;
    };
    result_.plan = planner::PlanTask(task_, planning);
    if (result_.plan.status == planner::PlanStatus::kInvalidTask) {
      result_.status = ExecutionStatus::kInvalidTask;
      result_.message = result_.plan.message;
      return std::move(result_);
    }
    if (result_.plan.status == planner::PlanStatus::kCancelled) {
      result_.status = ExecutionStatus::kCancelled;
      result_.message = "cancelled while planning";
      return std::move(result_);
    }
    if (result_.plan.status != planner::PlanStatus::kSuccess) {
      result_.status = ExecutionStatus::kPlanFailed;
      result_.message = "the plan failed, nothing was flown: " + result_.plan.message;
      return std::move(result_);
    }
    flown_task_ = planner::WithDerivedSteps(task_, result_.plan);
    steps_of_task_ = flown_task_.steps;
    result_.flown_steps = flown_task_.steps;
    result_.flown_plans = result_.plan.steps;
    for (std::size_t k = 0; k < flown_task_.steps.size(); ++k) {
      expected_.push_back(starts.count(static_cast<int>(k)) ? starts[static_cast<int>(k)]
                                                            : planner::WorldState{});
      plan_of_.push_back(0);
      planned_task_steps_.push_back(static_cast<int>(k));
    }
    try {
      scene_ = planner::InstantiateScene(flown_task_);
    } catch (const std::exception& e) {
      result_.status = ExecutionStatus::kInvalidTask;
      result_.message = e.what();
      return std::move(result_);
    }
    sim::SimulationContext simulation;
    simulation.cancel = context_.cancel;
    simulation.options = context_.simulator;
    simulation.on_checkpoint = [this](const sim::Checkpoint& c) { return OnCheckpoint(c); };
    simulation.on_step_start = [this](int flown, int task_step, double time_s) {
      ExecutionEvent e;
      e.kind = "step_started";
      e.flown = flown;
      e.task_step = task_step;
      e.action = task_step >= 0 && task_step < static_cast<int>(steps_of_task_.size())
                     ? planner::StepActionName(steps_of_task_[task_step])
                     : "";
      e.time_s = time_s;
      Emit(e);
    };
    result_.simulation = sim::Simulate(flown_task_, result_.plan, simulation);
    Assemble();
    return std::move(result_);
  }

 private:
  void Emit(const ExecutionEvent& event) const {
    if (context_.on_event) context_.on_event(event);
  }

  std::optional<sim::Continuation> OnCheckpoint(const sim::Checkpoint& c) {
    Attempt& attempt = checkpoints_[c.flown];
    attempt.flown = c.flown;
    attempt.task_step = c.task_step;
    attempt.success = c.succeeded;
    attempt.cut_short = c.cut_short;
    attempt.monitor = c.monitor;
    attempt.world = c.world;
    attempt.outcome = "ok";
    {
      ExecutionEvent e;
      e.kind = "step_finished";
      e.flown = c.flown;
      e.task_step = c.task_step;
      e.action = c.task_step >= 0 && c.task_step < static_cast<int>(steps_of_task_.size())
                     ? planner::StepActionName(steps_of_task_[c.task_step])
                     : "";
      e.time_s = c.world.time_s;
      e.success = c.succeeded;
      e.message = c.cut_short ? c.monitor : c.message;
      Emit(e);
    }
    if (context_.cancel && context_.cancel->load()) return sim::Continuation{.stop = true};
    std::string trigger, reason;
    int from = 0;  // the first planned step (flight index) still to do
    if (!c.succeeded) {
      trigger = "step_failed";
      reason = c.cut_short ? c.monitor : c.message;
      from = c.flown;
      attempt.outcome = "step_failed";
      attempt.observation = reason;
    } else if (!c.last && c.flown + 1 < static_cast<int>(expected_.size())) {
      reason = StartStateDifferences(expected_[c.flown + 1], c.world);
      if (!reason.empty()) {
        trigger = "start_state_violated";
        from = c.flown + 1;
        attempt.outcome = "start_state_violated";
        attempt.observation = reason;
      }
    }
    if (trigger.empty()) return std::nullopt;
    return Replanned(c, trigger, reason, from);
  }

  // Replans what is still to do after checkpoint c, from flight index `from` on: the remaining
  // steps (a task with steps) or the task's goals (a task with goals), from the measured world.
  std::optional<sim::Continuation> Replanned(const sim::Checkpoint& c, const std::string& trigger,
                                             const std::string& reason, int from) {
    const bool goals = !task_.goals.empty();
    const int first = planned_task_steps_[from];
    const std::string first_label = StepLabel(steps_of_task_[first]);
    Replan replan;
    replan.index = static_cast<int>(result_.replans.size()) + 1;
    replan.after_flown = c.flown;
    replan.task_step = first;
    replan.trigger = trigger;
    replan.reason = reason;
    replan.time_s = c.world.time_s;
    replan.mode = goals ? "goals" : "steps";
    // A task with goals derives new steps at every replan: its replans are counted per action.
    const std::string what = goals ? first_label : "step " + std::to_string(first);
    int& count = replans_of_step_[what];
    const double left = options_.replan_budget_s - result_.replan_time_s;
    if (count >= options_.max_replans_per_step || left <= 0.0) {
      replan.status = "refused";
      replan.message =
          options_.max_replans_per_step == 0 ? "replanning is off (max_replans_per_step 0)"
          : count >= options_.max_replans_per_step
              ? what + " was replanned " + std::to_string(count) +
                    " times already (max_replans_per_step " +
                    std::to_string(options_.max_replans_per_step) + ")"
              : "the replan budget of " + Num(options_.replan_budget_s) + " s is spent";
      stop_message_ = "step " + std::to_string(first) + " (" +
                      planner::StepActionName(steps_of_task_[first]) +
                      ") could not be recovered: " + reason + "; " + replan.message;
      result_.replans.push_back(replan);
      return sim::Continuation{.stop = true};
    }
    ++count;
    {
      ExecutionEvent e;
      e.kind = "replanning";
      e.flown = c.flown;
      e.task_step = first;
      e.time_s = c.world.time_s;
      e.message = trigger + ": " + reason;
      Emit(e);
    }
    std::vector<planner::Step> steps;
    std::vector<int> task_steps;
    planner::Task task;
    if (goals) {
      task = task_;
    } else {
      // The steps to plan: recoveries, then the remaining steps.
      std::vector<planner::Step> remaining(result_.flown_steps.begin() + from,
                                           result_.flown_steps.end());
      std::vector<int> remaining_task_steps(planned_task_steps_.begin() + from,
                                            planned_task_steps_.end());
      Recoveries(c.world, from, remaining, &steps, &task_steps);
      steps.insert(steps.end(), remaining.begin(), remaining.end());
      task_steps.insert(task_steps.end(), remaining_task_steps.begin(), remaining_task_steps.end());
      FixHolding(c.world.held_object, &steps, &task_steps);
      replan.recovery_steps = static_cast<int>(steps.size() - remaining.size());
      task = flown_task_;
      task.steps = steps;
      task.goals.clear();
    }
    task.planner.time_limit_s = std::min(task.planner.time_limit_s, left);
    planner::PlanningContext planning;
    planning.cancel = context_.cancel;
    std::map<int, planner::WorldState> starts;
    planning.on_step_start = [&starts](int step, const planner::WorldState& world) {
      if (step == 0) starts.clear();  // a goal replan's next symbolic plan
      starts[step] = world;
    };
    const Clock::time_point t0 = Clock::now();
    std::vector<double> ready;  // when each step's plan was done [s after t0]
    planning.on_step = [&ready, t0](int step, int, const planner::StepPlan&) {
      if (step == 0) ready.clear();
      ready.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
    };
    const planner::PlanResult plan =
        goals ? planner::PlanGoalTaskFrom(task, MeasuredWorld(c), planning)
              : planner::PlanTaskFrom(task, MeasuredWorld(c), planning);
    replan.planning_time_s = std::chrono::duration<double>(Clock::now() - t0).count();
    result_.replan_time_s += replan.planning_time_s;
    replan.status = planner::PlanStatusName(plan.status);
    replan.message = plan.message;
    if (goals && plan.goal_planning) {
      steps = plan.goal_planning->steps;
      for (std::size_t i = 0; i < steps.size(); ++i) {
        task_steps.push_back(static_cast<int>(steps_of_task_.size() + i));
      }
    }
    for (const planner::Step& s : steps) replan.steps.push_back(StepLabel(s));
    replan.task_steps = task_steps;
    replan.latency_s = plan.status == planner::PlanStatus::kSuccess
                           ? ResumeLatency(ready, plan, replan.planning_time_s)
                           : replan.planning_time_s;
    {
      ExecutionEvent e;
      e.kind = "replanned";
      e.flown = c.flown;
      e.task_step = first;
      e.time_s = c.world.time_s;
      e.success = plan.status == planner::PlanStatus::kSuccess;
      e.message = plan.status == planner::PlanStatus::kSuccess
                      ? "replanned " + std::to_string(steps.size()) + " steps"
                      : plan.message;
      Emit(e);
    }
    result_.replans.push_back(replan);
    if (plan.status != planner::PlanStatus::kSuccess || steps.size() != plan.steps.size()) {
      stop_message_ =
          "step " + std::to_string(first) + " (" + planner::StepActionName(steps_of_task_[first]) +
          ") could not be recovered: " + reason + "; the replan failed: " + plan.message;
      return sim::Continuation{.stop = true};
    }
    if (goals) steps_of_task_.insert(steps_of_task_.end(), steps.begin(), steps.end());
    sim::Continuation next;
    next.steps = steps;
    next.plans = plan.steps;
    next.task_steps = task_steps;
    expected_.resize(c.flown + 1);
    plan_of_.resize(c.flown + 1);
    planned_task_steps_.resize(c.flown + 1);
    result_.flown_steps.resize(c.flown + 1);
    result_.flown_plans.resize(c.flown + 1);
    result_.flown_steps.insert(result_.flown_steps.end(), steps.begin(), steps.end());
    result_.flown_plans.insert(result_.flown_plans.end(), plan.steps.begin(), plan.steps.end());
    for (std::size_t i = 0; i < steps.size(); ++i) {
      expected_.push_back(starts.count(static_cast<int>(i)) ? starts[static_cast<int>(i)]
                                                            : planner::WorldState{});
      plan_of_.push_back(replan.index);
      planned_task_steps_.push_back(task_steps[i]);
    }
    return next;
  }

  // How long the robot waits for a successful replan before it flies on: the planner hands over
  // each step as soon as it is planned (`ready`: the times [s] each step's plan was done), the
  // first flies at once, and step k flies when step k−1's flight is over or when it is planned,
  // whichever is later. The wait is the first step's planning time plus every such stall, i.e.
  // the hover time a real-time execution spends on this replan. `total` when `ready` does not
  // match the plan's steps.
  static double ResumeLatency(const std::vector<double>& ready, const planner::PlanResult& plan,
                              double total) {
    if (ready.empty() || ready.size() != plan.steps.size()) return total;
    double t = ready[0];  // [s after the replan began] the flight of step k may start
    double waited = ready[0];
    for (std::size_t k = 0; k < plan.steps.size(); ++k) {
      if (ready[k] > t) {
        waited += ready[k] - t;
        t = ready[k];
      }
      t += plan.steps[k].trajectory ? plan.steps[k].trajectory->duration() : 0.0;
    }
    return waited;
  }

  // Completed move_joint steps (flown before `from` and succeeded) whose effect is lost (the joint
  // is back away from the value the step set) and that the remaining steps do not set again before
  // anything else: the task's steps from the pick that grasped the object through the release
  // after the move, to make it again.
  void Recoveries(const sim::WorldObservation& world, int from,
                  const std::vector<planner::Step>& remaining, std::vector<planner::Step>* steps,
                  std::vector<int>* task_steps) const {
    std::map<std::string, int>
        last_move;  // joint -> the task step of the last completed move_joint
    for (int j = 0; j < from; ++j) {
      const auto done = checkpoints_.find(j);
      if (done == checkpoints_.end() || !done->second.success) continue;
      if (const auto* move = std::get_if<planner::MoveJointStep>(&result_.flown_steps[j])) {
        last_move[move->object + "/" + move->joint] = planned_task_steps_[j];
      }
    }
    for (const auto& [joint, m] : last_move) {
      const auto* move = std::get_if<planner::MoveJointStep>(&flown_task_.steps[m]);
      if (move == nullptr) continue;
      const auto it =
          std::find(world.object_joint_names.begin(), world.object_joint_names.end(), joint);
      if (it == world.object_joint_names.end()) continue;
      const double value = world.object_joint_values[it - world.object_joint_names.begin()];
      double tolerance = kStartJointTolerance;
      if (const planner::SceneObject* o = flown_task_.FindObject(move->object); o && o->model) {
        if (const auto j = o->model->FindJoint(move->joint))
          tolerance = StartTolerance(o->model->joint(*j));
      }
      if (std::abs(value - move->to) <= std::max(move->tolerance, tolerance)) continue;
      if (SetsAgainFirst(remaining, *move)) continue;
      int pick = m;
      while (pick > 0 && !std::holds_alternative<planner::PickStep>(flown_task_.steps[pick]))
        --pick;
      int release = m;
      while (release + 1 < static_cast<int>(flown_task_.steps.size()) &&
             !std::holds_alternative<planner::ReleaseStep>(flown_task_.steps[release])) {
        ++release;
      }
      for (int k = pick; k <= release; ++k) {
        steps->push_back(flown_task_.steps[k]);
        task_steps->push_back(k);
      }
    }
  }

  // Do the remaining steps move `move`'s joint again before doing anything but grasping and
  // letting go of its object?
  static bool SetsAgainFirst(const std::vector<planner::Step>& remaining,
                             const planner::MoveJointStep& move) {
    for (const planner::Step& step : remaining) {
      if (const auto* m = std::get_if<planner::MoveJointStep>(&step)) {
        return m->object == move.object && m->joint == move.joint;
      }
      const auto* pick = std::get_if<planner::PickStep>(&step);
      if (pick && pick->object == move.object) continue;
      if (std::holds_alternative<planner::ReleaseStep>(step)) continue;
      return false;
    }
    return false;
  }

  // Makes the steps' holding consistent with the hand now holding `held`: a pick before a step
  // that needs an object the hand does not hold, a release before a pick while something is
  // held, no release with nothing held.
  void FixHolding(std::string held, std::vector<planner::Step>* steps,
                  std::vector<int>* task_steps) const {
    std::vector<planner::Step> out;
    std::vector<int> out_task;
    for (std::size_t i = 0; i < steps->size(); ++i) {
      const planner::Step& step = (*steps)[i];
      const int task_step = (*task_steps)[i];
      if (std::holds_alternative<planner::ReleaseStep>(step)) {
        if (held.empty()) continue;
        held.clear();
      } else if (const auto* pick = std::get_if<planner::PickStep>(&step)) {
        if (!held.empty()) {
          out.push_back(PutDown(held));
          out_task.push_back(task_step);
        }
        held = pick->object;
      } else {
        const std::string needed = NeedsHeld(step);
        if (!needed.empty() && needed != held) {
          if (!held.empty()) {
            out.push_back(PutDown(held));
            out_task.push_back(task_step);
          }
          out.push_back(PickOf(needed, task_step));
          out_task.push_back(task_step);
          held = needed;
        }
        if (const auto* place = std::get_if<planner::PlaceStep>(&step); place && place->release)
          held.clear();
      }
      out.push_back(step);
      out_task.push_back(task_step);
    }
    *steps = std::move(out);
    *task_steps = std::move(out_task);
  }

  // Letting go of the held `object`: placed back where the last flown pick of it found it (into the
  // container it was in then), or, when no flown pick of it is known, released where it is.
  planner::Step PutDown(const std::string& object) const {
    for (int j = static_cast<int>(result_.flown_steps.size()) - 1; j >= 0; --j) {
      const auto* pick = std::get_if<planner::PickStep>(&result_.flown_steps[j]);
      if (pick == nullptr || pick->object != object) continue;
      if (j >= static_cast<int>(expected_.size()) || expected_[j].objects.empty()) break;
      const planner::WorldState& before = expected_[j];
      const int o = before.FindObject(object);
      if (o < 0) break;
      planner::PlaceStep place;
      place.object = object;
      place.X_WO = planner::ObjectRootPose(before, o);
      const planner::ObjectState& state = before.objects[o];
      if (state.parent_object >= 0) {
        const planner::ObjectState& parent = before.objects[state.parent_object];
        place.into_object = parent.name;
        place.into_link = parent.model->link(state.parent_link).name;
      }
      return place;
    }
    return planner::ReleaseStep{};
  }

  // The task's last pick of `object` before step `before` (its link and grasp), or a pick of the
  // object's root link.
  planner::Step PickOf(const std::string& object, int before) const {
    for (int k = std::min(before, static_cast<int>(flown_task_.steps.size())) - 1; k >= 0; --k) {
      if (const auto* pick = std::get_if<planner::PickStep>(&flown_task_.steps[k]);
          pick && pick->object == object) {
        return *pick;
      }
    }
    planner::PickStep pick;
    pick.object = object;
    pick.link = object;
    if (const planner::SceneObject* o = flown_task_.FindObject(object); o && o->model) {
      pick.link = o->model->link(o->model->root_link()).name;
    }
    return pick;
  }

  // The pose a replan takes for an object the plan expected at X_expected and the simulation
  // measures at X_measured: the measurement, but what rests where the plan put it keeps the plan's
  // height and tilt (a resting object settles a millimetre into its support and tips by a few
  // milliradians; the plan's pose is the one its grasps and clearances were made for).
  static Eigen::Isometry3d Perceived(const Eigen::Isometry3d& X_expected,
                                     const Eigen::Isometry3d& X_measured) {
    Eigen::Isometry3d X = X_measured;
    if (std::abs(X_measured.translation().z() - X_expected.translation().z()) < kSettleHeight) {
      X.translation().z() = X_expected.translation().z();
    }
    const Eigen::Vector3d z_expected = X_expected.linear().col(2),
                          z_measured = X_measured.linear().col(2);
    if (std::acos(std::clamp(z_expected.dot(z_measured), -1.0, 1.0)) < kSettleTilt) {
      // The expected orientation turned about the world z axis by the measured change of heading.
      const Eigen::Vector3d x_expected = X_expected.linear().col(0),
                            x_measured = X_measured.linear().col(0);
      const double yaw =
          std::atan2(x_measured.y(), x_measured.x()) - std::atan2(x_expected.y(), x_expected.x());
      X.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * X_expected.linear();
    }
    return X;
  }
  static constexpr double kSettleHeight = 0.005;  // [m]
  static constexpr double kSettleTilt = 0.1;      // [rad]

  // The planner's world state for a replan after checkpoint c: the expected state of the flown
  // step (its objects, parents, held stack) with what was measured written over it.
  planner::WorldState MeasuredWorld(const sim::Checkpoint& c) const {
    const sim::WorldObservation& m = c.world;
    planner::WorldState w = expected_[c.flown];
    if (w.objects.empty()) w = scene_.start;
    const planner::Model& robot = *scene_.robot.model;
    w.X_W_base = m.X_WB;
    for (std::size_t j = 0; j < m.arm_joint_names.size(); ++j) {
      if (const auto index = robot.FindJoint(m.arm_joint_names[j])) {
        const planner::Joint& joint = robot.joint(*index);
        w.robot_q[joint.q_index] =
            std::clamp(m.arm_q[static_cast<int>(j)], joint.limits.lower, joint.limits.upper);
      }
    }
    if (!scene_.robot.gripper_joint.empty()) {
      if (const auto index = robot.FindJoint(scene_.robot.gripper_joint)) {
        const planner::Joint& joint = robot.joint(*index);
        w.robot_q[joint.q_index] = std::clamp(m.gripper_q, joint.limits.lower, joint.limits.upper);
      }
    }
    // Object joints first (a parent link's pose depends on them), then the free objects' poses.
    for (planner::ObjectState& object : w.objects) {
      const planner::Model& model = *object.model;
      for (int j = 0; j < model.num_joints(); ++j) {
        const planner::Joint& joint = model.joint(j);
        if (joint.type == planner::JointType::kFixed || joint.mimic) continue;
        const std::string name = object.name + "/" + joint.name;
        const auto it = std::find(m.object_joint_names.begin(), m.object_joint_names.end(), name);
        if (it == m.object_joint_names.end()) continue;
        object.q[joint.q_index] =
            std::clamp(m.object_joint_values[it - m.object_joint_names.begin()], joint.limits.lower,
                       joint.limits.upper);
      }
    }
    // The held stack: what the hand holds now.
    const std::string expected_held = w.held.empty() ? "" : w.objects[w.held.back().object].name;
    if (expected_held != m.held_object) {
      while (!w.held.empty()) {
        const int o = w.held.back().object;
        w.held.pop_back();
        w.objects[o].parent_object = -1;
        w.objects[o].parent_link = -1;
      }
    }
    for (std::size_t i = 0; i < w.objects.size() && i < m.X_WO.size(); ++i) {
      planner::ObjectState& object = w.objects[i];
      if (!object.movable || object.model->num_positions() > 0) continue;
      Eigen::Isometry3d X_WP = Eigen::Isometry3d::Identity();
      if (object.parent_object >= 0) {
        planner::KinematicsData data =
            planner::MakeKinematicsData(*w.objects[object.parent_object].model);
        planner::CalcObjectLinkPoses(w, object.parent_object, &data);
        X_WP = data.X_WL[object.parent_link];
      }
      object.X_P_root =
          X_WP.inverse() * Perceived(planner::ObjectRootPose(w, static_cast<int>(i)), m.X_WO[i]);
    }
    if (!m.held_object.empty() && expected_held != m.held_object) {
      const int o = w.FindObject(m.held_object);
      if (o >= 0) {
        if (const auto link = w.objects[o].model->FindLink(m.held_link)) {
          planner::Grasp(scene_.robot, o, *link, &w);
        }
      }
    }
    return w;
  }

  void Assemble() {
    const sim::SimulationResult& s = result_.simulation;
    for (std::size_t k = 0; k < s.steps.size(); ++k) {
      const sim::StepSimulation& step = s.steps[k];
      Attempt a;
      const auto it = checkpoints_.find(static_cast<int>(k));
      if (it != checkpoints_.end()) a = it->second;
      a.flown = static_cast<int>(k);
      a.task_step = k < s.task_steps.size() ? s.task_steps[k] : static_cast<int>(k);
      a.action = step.action;
      a.plan = k < plan_of_.size() ? plan_of_[k] : 0;
      a.start_s = step.start_time_s;
      a.end_s = step.end_time_s;
      a.success = step.success;
      a.message = step.message;
      if (it == checkpoints_.end()) a.outcome = step.success ? "ok" : "step_failed";
      result_.attempts.push_back(std::move(a));
    }
    switch (s.status) {
      case sim::SimulationStatus::kCancelled:
        result_.status = ExecutionStatus::kCancelled;
        result_.message = s.message;
        return;
      case sim::SimulationStatus::kDiverged:
        result_.status = ExecutionStatus::kFailed;
        result_.message = "the simulation diverged: " + s.message;
        return;
      case sim::SimulationStatus::kInvalidPlan:
      case sim::SimulationStatus::kInvalidTask:
        result_.status = ExecutionStatus::kInvalidTask;
        result_.message = s.message;
        return;
      default:
        break;
    }
    if (!stop_message_.empty()) {
      result_.status = ExecutionStatus::kFailed;
      result_.message = stop_message_;
      return;
    }
    if (!result_.attempts.empty() && !result_.attempts.back().success) {
      result_.status = ExecutionStatus::kFailed;
      result_.message = "the last step failed: " + result_.attempts.back().message;
      return;
    }
    result_.status = ExecutionStatus::kSuccess;
    result_.message = result_.replans.empty()
                          ? "every step succeeded"
                          : "every step done, after " + std::to_string(result_.replans.size()) +
                                (result_.replans.size() == 1 ? " replan" : " replans");
  }

  const planner::Task& task_;
  ExecutionOptions options_;
  const ExecutionContext& context_;
  ExecutionResult result_;
  planner::Task flown_task_;
  planner::SceneInstance scene_;
  // Per flown step (the simulation's steps, planned so far): the planner's world at its start,
  // the plan it comes from (0: initial, r: replan r), the task step it stands for.
  std::vector<planner::WorldState> expected_;
  std::vector<int> plan_of_;
  std::vector<int> planned_task_steps_;
  std::map<int, Attempt> checkpoints_;
  // Replans so far per task step ("step 3"), or, for a task with goals, per action ("pick(toy)").
  std::map<std::string, int> replans_of_step_;
  // The task's steps: the first plan's, and, for a task with goals, those every goal replan
  // derived (Attempt::task_step and Replan::task_steps index this).
  std::vector<planner::Step> steps_of_task_;
  std::string stop_message_;
};

}  // namespace

planner::Task FlownTask(const planner::Task& task, const ExecutionResult& result) {
  planner::Task out = planner::WithDerivedSteps(task, result.plan);
  out.goals.clear();
  out.steps = result.flown_steps;
  out.steps.resize(std::min(out.steps.size(), result.simulation.steps.size()));
  return out;
}

planner::PlanResult FlownPlan(const ExecutionResult& result) {
  planner::PlanResult plan = result.plan;
  plan.goal_planning.reset();
  plan.steps = result.flown_plans;
  plan.steps.resize(std::min(plan.steps.size(), result.simulation.steps.size()));
  plan.failed_step = -1;
  plan.duration_s = 0.0;
  for (const planner::StepPlan& step : plan.steps) {
    if (step.trajectory) plan.duration_s += step.trajectory->duration();
  }
  return plan;
}

std::vector<ReplanMark> ReplanMarks(const ExecutionResult& result) {
  std::vector<ReplanMark> marks;
  for (const Replan& r : result.replans) {
    ReplanMark m;
    m.time_s = r.time_s;
    m.label = "R" + std::to_string(r.index);
    m.ok = r.status == "success";
    m.detail = "replan " + std::to_string(r.index) + " (" + r.trigger + " at step " +
               std::to_string(r.task_step) + "): " + r.reason + " -> " + r.status;
    if (m.ok) m.detail += ", " + std::to_string(r.steps.size()) + " steps";
    marks.push_back(std::move(m));
  }
  return marks;
}

ExecutionResult Execute(const planner::Task& task, const ExecutionOptions& options,
                        const ExecutionContext& context) {
  ValidateExecutionOptions(options);
  Executor executor(task, options, context);
  return executor.Run();
}

}  // namespace uamp::exec
