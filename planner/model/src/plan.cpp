#include "uamp/model/plan.h"

namespace uamp::planner {

const char* PlanStatusName(PlanStatus status) {
  switch (status) {
    case PlanStatus::kSuccess:
      return "success";
    case PlanStatus::kInvalidStart:
      return "invalid_start";
    case PlanStatus::kInfeasible:
      return "infeasible";
    case PlanStatus::kNoPath:
      return "no_path";
    case PlanStatus::kCollision:
      return "collision";
    case PlanStatus::kTimeout:
      return "timeout";
    case PlanStatus::kCancelled:
      return "cancelled";
    case PlanStatus::kSkipped:
      return "skipped";
    case PlanStatus::kInvalidTask:
      return "invalid_task";
  }
  return "unknown";
}

const char* StepEventName(StepEvent::Kind kind) {
  switch (kind) {
    case StepEvent::Kind::kGripperClose:
      return "gripper_close";
    case StepEvent::Kind::kAttach:
      return "attach";
    case StepEvent::Kind::kGripperOpen:
      return "gripper_open";
    case StepEvent::Kind::kDetach:
      return "detach";
  }
  return "unknown";
}

}  // namespace uamp::planner
