// Parsing and validation of the task document uamp.task/1: structure first (every field of the
// document), then paths, models and the step sequence. Every problem is collected; nothing stops at
// the first.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "json_checks.h"
#include "uamp/model/workspace.h"
#include "uamp/model_io/mesh.h"
#include "uamp/proto/paths.h"
#include "uamp/proto/task.h"

namespace uamp::proto {
namespace {

using detail::Bound;
using detail::Checker;
using detail::Describe;
using detail::FormatNumber;
using detail::JoinNames;
using detail::Json;
using detail::Quote;
using planner::Joint;
using planner::JointType;
using planner::Model;
using planner::ObjectKind;
using planner::SceneObject;
using planner::Step;
using planner::Task;

std::string TaskTooDeepMessage() {
  return detail::TooDeepMessage(kMaxTaskDepth) + "; a task document needs far fewer";
}

constexpr std::string_view kTopKeys[] = {"format",  "name",       "robot",     "start",
                                         "scene",   "steps",      "goals",     "places",
                                         "planner", "simulation", "extensions"};
constexpr std::string_view kRobotKeys[] = {"urdf", "end_effector", "gripper_joint", "base"};
constexpr std::string_view kRobotBases[] = {"floating"};
constexpr std::string_view kStartKeys[] = {"base", "joints"};
constexpr std::string_view kObjectKinds[] = {"urdf", "box", "cylinder", "sphere", "mesh"};
constexpr std::string_view kAnyObjectKeys[] = {"name",    "urdf",  "box",       "cylinder",
                                               "sphere",  "mesh",  "pose",      "joints",
                                               "movable", "fixed", "containers"};
constexpr std::string_view kUrdfObjectKeys[] = {"name",    "urdf",  "pose",      "joints",
                                                "movable", "fixed", "containers"};
constexpr std::string_view kBoxObjectKeys[] = {"name",    "box",   "pose",
                                               "movable", "fixed", "containers"};
constexpr std::string_view kCylinderObjectKeys[] = {"name",    "cylinder", "pose",
                                                    "movable", "fixed",    "containers"};
constexpr std::string_view kSphereObjectKeys[] = {"name",    "sphere", "pose",
                                                  "movable", "fixed",  "containers"};
constexpr std::string_view kMeshObjectKeys[] = {"name",    "mesh",  "pose",
                                                "movable", "fixed", "containers"};
constexpr std::string_view kContainerKeys[] = {"joint", "handle",   "grasp", "closed",
                                               "open",  "capacity", "height"};
constexpr std::string_view kGoalKinds[] = {"inside", "on", "joint", "held", "at"};
constexpr std::string_view kAtKeys[] = {"base"};
constexpr std::string_view kPlaceHintKeys[] = {"pose", "region", "tolerance", "straight"};
constexpr std::string_view kRegionKeys[] = {"min", "max"};
constexpr int kMaxCapacity = 1000;
constexpr std::string_view kBoxKeys[] = {"size"};
constexpr std::string_view kCylinderKeys[] = {"radius", "length"};
constexpr std::string_view kSphereKeys[] = {"radius"};
constexpr std::string_view kMeshKeys[] = {"file", "scale"};
constexpr std::string_view kActions[] = {"goto", "pick", "place", "move_joint", "release"};
constexpr std::string_view kGotoKeys[] = {"action", "base", "ee", "tolerance"};
constexpr std::string_view kPickKeys[] = {"action", "object", "link", "grasp"};
constexpr std::string_view kPlaceKeys[] = {"action", "object",  "pose",    "tolerance",
                                           "into",   "release", "straight"};
constexpr std::string_view kMoveJointKeys[] = {"action", "object", "joint", "to", "tolerance"};
constexpr std::string_view kReleaseKeys[] = {"action", "retreat"};
constexpr std::string_view kToleranceKeys[] = {"position", "orientation"};
constexpr std::string_view kPlannerKeys[] = {"seed",
                                             "sampler",
                                             "sampling_time_s",
                                             "optimizer",
                                             "waypoints",
                                             "time_limit_s",
                                             "safety_distance",
                                             "velocity_weight",
                                             "acceleration_weight",
                                             "mode",
                                             "symbolic_search",
                                             "goal_attempts",
                                             "workspace"};
constexpr std::string_view kWorkspaceKeys[] = {"min", "max"};
constexpr std::string_view kSimulationKeys[] = {"seed",
                                                "duration_margin_s",
                                                "noise",
                                                "delay_s",
                                                "wind",
                                                "physics_step_s",
                                                "allocation",
                                                "downwash",
                                                "wind_velocity",
                                                "mismatch",
                                                "degraded_generator",
                                                "noise_scale",
                                                "faults"};
// Each fault type's keys beyond "type", "at_s" and "before_step" (FaultType order).
constexpr std::string_view kFaultPoseKeys[] = {"type",   "at_s",          "before_step",
                                               "object", "translation_m", "yaw_rad"};
constexpr std::string_view kFaultJointValueKeys[] = {"type",   "at_s",  "before_step",
                                                     "object", "joint", "value"};
constexpr std::string_view kFaultFrictionKeys[] = {
    "type", "at_s", "before_step", "object", "joint", "friction_scale", "damping_scale"};
constexpr std::string_view kFaultGripKeys[] = {"type", "at_s", "before_step", "scale",
                                               "duration_s"};
constexpr std::string_view kFaultGustKeys[] = {"type",          "at_s",       "before_step",
                                               "amplitude_m_s", "duration_s", "direction"};
constexpr std::string_view kFaultMassKeys[] = {"type", "at_s", "before_step", "object", "scale"};
constexpr std::string_view kWindVelocityKeys[] = {"mean_m_s", "gust", "turbulence"};
constexpr std::string_view kGustKeys[] = {"start_s", "duration_s", "amplitude_m_s", "direction"};
constexpr std::string_view kTurbulenceKeys[] = {"sigma_m_s", "length_scale_m", "airspeed_m_s",
                                                "seed"};
constexpr std::string_view kMismatchKeys[] = {"mass_scale",        "inertia_scale",
                                              "com_offset_m",      "thrust_scale",
                                              "drag_torque_scale", "motor_time_constant_scale",
                                              "gimbal_rate_scale"};
constexpr std::string_view kDegradedGeneratorKeys[] = {"index", "thrust_scale"};

constexpr std::int64_t kMaxSeed = std::numeric_limits<std::uint32_t>::max();

using JointValues = std::vector<std::pair<std::string, double>>;

// A container annotation as written, checked once the object's model is loaded.
struct DraftContainer {
  std::string pointer;
  planner::ContainerSpec spec;
};

struct DraftObject {
  std::string pointer;
  std::optional<std::string> name;  // When the name itself is valid.
  bool valid = false;               // Every field structurally valid.
  SceneObject object;
  std::string path_pointer;  // The "urdf" or "mesh/file" field.
  std::string written_path;
  bool path_ok = false;
  JointValues joints;
  std::vector<DraftContainer> containers;
};

struct DraftGoal {
  std::string pointer;  // of the fact's value, e.g. /goals/0/inside
  std::optional<planner::GoalFact> fact;
};

struct DraftStep {
  std::string pointer;
  std::string action;           // Empty when the action itself is invalid.
  std::optional<Step> step;     // Set when every field is structurally valid.
  std::optional<bool> release;  // place: the release flag, when readable.
};

// What the gripper holds between steps, as far as validation can tell.
struct Held {
  enum class State { kNothing, kObject, kUnknown };
  State state = State::kNothing;
  std::string object;
  std::string link;
  std::string since;  // Pointer of the pick step.
};

const char* JointUnit(const Joint& joint) {
  return joint.type == JointType::kPrismatic ? "m" : "rad";
}

bool IsSettable(const Joint& joint) {
  return joint.type != JointType::kFixed && !joint.mimic.has_value();
}

std::vector<std::string> LinkNames(const Model& model) {
  std::vector<std::string> names;
  for (const planner::Link& link : model.links()) names.push_back(link.name);
  return names;
}

std::vector<std::string> SettableJointNames(const Model& model) {
  std::vector<std::string> names;
  for (const Joint& joint : model.joints()) {
    if (IsSettable(joint)) names.push_back(joint.name);
  }
  return names;
}

class TaskParser {
 public:
  TaskParser(const TaskContext& context, std::vector<Problem>* problems,
             std::vector<Problem>* warnings)
      : context_(context), problems_(problems), warnings_(warnings), check_(problems) {
    load_model_ = context.load_model ? context.load_model : DefaultModelLoader(context.data_dir);
  }

  std::optional<Task> Parse(const Json& document) {
    ParseStructure(document);
    ResolvePaths();
    LoadModels();
    CheckRobotModel();
    CheckObjectModels();
    CheckSteps();
    CheckGoals();
    CheckFaults();
    if (!problems_->empty()) return std::nullopt;
    Task task = Assemble();
    CheckWorkspace(task);
    if (!problems_->empty()) return std::nullopt;
    return task;
  }

 private:
  // --- Structure
  // ------------------------------------------------------------------------------------

  void ParseStructure(const Json& document) {
    if (!check_.Object(document, "", kTopKeys, "the document to be a JSON object")) return;
    if (const Json* format = check_.Required(
            document, "", "format", " (the first key of a task is \"format\": \"uamp.task/1\")")) {
      if (!format->is_string()) {
        check_.Report("/format", "expected the string \"uamp.task/1\", got " + Describe(*format));
      } else if (format->get<std::string>() != kTaskFormat) {
        check_.Report("/format", "unsupported format " + Describe(*format) +
                                     " (this version of uamp reads \"uamp.task/1\")");
      }
    }
    if (const Json* name = Checker::Member(document, "name")) {
      if (auto text = check_.String(*name, "/name")) task_.name = *text;
    }
    ParseRobot(Checker::Member(document, "robot"));
    if (const Json* start = Checker::Member(document, "start")) ParseStart(*start);
    if (const Json* scene = Checker::Member(document, "scene")) ParseScene(*scene);
    if (const Json* steps = Checker::Member(document, "steps")) ParseSteps(*steps);
    if (const Json* goals = Checker::Member(document, "goals")) {
      ParseGoals(*goals);
      if (!steps_.empty()) {
        check_.Report("/goals",
                      "a task has \"steps\" or \"goals\", not both: the goals make the steps; "
                      "remove one");
      }
    }
    if (const Json* places = Checker::Member(document, "places")) ParsePlaces(*places);
    if (const Json* planner = Checker::Member(document, "planner")) ParsePlanner(*planner);
    if (const Json* simulation = Checker::Member(document, "simulation"))
      ParseSimulation(*simulation);
    if (const Json* extensions = Checker::Member(document, "extensions")) {
      if (!extensions->is_object()) {
        check_.Report("/extensions",
                      "expected an object (its content is free), got " + Describe(*extensions));
      } else {
        task_.extensions_json = extensions->dump();
      }
    }
  }

  void ParseRobot(const Json* robot) {
    std::vector<std::string_view> builtin_names;
    for (const planner::BuiltinRobot& b : planner::kBuiltinRobots) builtin_names.push_back(b.name);
    if (robot == nullptr) {
      // Default: the first built-in robot.
      task_.robot.builtin_name = std::string(planner::kBuiltinRobots[0].name);
      robot_pointer_ = "/robot";
      robot_written_ = std::string(planner::kBuiltinRobots[0].urdf_uri);
      robot_valid_ = true;
      return;
    }
    if (robot->is_string()) {
      const std::string name = robot->get<std::string>();
      for (const planner::BuiltinRobot& b : planner::kBuiltinRobots) {
        if (b.name == name) {
          task_.robot.builtin_name = name;
          robot_pointer_ = "/robot";
          robot_written_ = std::string(b.urdf_uri);
          robot_valid_ = true;
          return;
        }
      }
      check_.Report("/robot", "unknown robot " + Quote(name) +
                                  " (built-in robots: " + JoinNames(builtin_names) +
                                  R"(; for your own model write {"urdf": "path/to/robot.urdf"}))");
      return;
    }
    if (!check_.Object(*robot, "/robot", kRobotKeys,
                       R"(a built-in robot name (e.g. "uam") or {"urdf": "path/to/robot.urdf"})")) {
      return;
    }
    const std::size_t before = check_.problem_count();
    if (const Json* urdf = check_.Required(*robot, "/robot", "urdf", " (the robot's URDF file)")) {
      if (auto path = check_.String(*urdf, "/robot/urdf")) {
        robot_written_ = *path;
        robot_pointer_ = "/robot/urdf";
      }
    }
    if (const Json* ee = Checker::Member(*robot, "end_effector")) {
      end_effector_override_ = check_.String(*ee, "/robot/end_effector");
    }
    if (const Json* gripper = Checker::Member(*robot, "gripper_joint")) {
      gripper_joint_override_ = check_.String(*gripper, "/robot/gripper_joint");
    }
    if (const Json* base = Checker::Member(*robot, "base")) {
      check_.Enum(*base, "/robot/base", kRobotBases, "base", "bases");
    }
    robot_valid_ = check_.problem_count() == before;
  }

  void ParseStart(const Json& start) {
    if (!check_.Object(start, "/start", kStartKeys)) return;
    if (const Json* base = Checker::Member(start, "base")) {
      if (auto X_WB = check_.Pose(*base, "/start/base")) task_.start.X_WB = *X_WB;
    }
    if (const Json* joints = Checker::Member(start, "joints")) {
      if (auto values = check_.NumberMap(*joints, "/start/joints")) {
        start_joints_ = *values;
        start_joints_valid_ = true;
      }
    }
  }

  void ParseScene(const Json& scene) {
    if (!scene.is_array()) {
      check_.Report("/scene", "expected an array of objects, got " + Describe(scene));
      scene_readable_ = false;
      return;
    }
    for (std::size_t i = 0; i < scene.size(); ++i) {
      objects_.push_back(ParseObject(scene[i], PointerAppend("/scene", i)));
    }
    // Unique names.
    for (std::size_t i = 0; i < objects_.size(); ++i) {
      if (!objects_[i].name) continue;
      for (std::size_t j = 0; j < i; ++j) {
        if (objects_[j].name == objects_[i].name) {
          check_.Report(objects_[i].pointer + "/name",
                        "duplicate object name " + Quote(*objects_[i].name) + " (also " +
                            objects_[j].pointer + "/name); names must be unique");
          objects_[i].valid = false;
          break;
        }
      }
    }
  }

  DraftObject ParseObject(const Json& value, const std::string& pointer) {
    DraftObject draft;
    draft.pointer = pointer;
    if (!value.is_object()) {
      check_.Report(pointer, "expected an object (a scene object), got " + Describe(value));
      return draft;
    }
    const std::size_t before = check_.problem_count();
    // Which kind? Exactly one of the kind keys.
    std::vector<std::string> kinds;
    for (const std::string_view kind : kObjectKinds) {
      if (Checker::Member(value, kind) != nullptr) kinds.emplace_back(kind);
    }
    SceneObject& object = draft.object;
    std::span<const std::string_view> keys = kAnyObjectKeys;
    std::string kind_context;
    if (kinds.size() == 1) {
      const std::string& kind = kinds[0];
      kind_context = " for a " + kind + " object";
      if (kind == "urdf") {
        object.kind = ObjectKind::kUrdf;
        keys = kUrdfObjectKeys;
      } else if (kind == "box") {
        object.kind = ObjectKind::kBox;
        keys = kBoxObjectKeys;
      } else if (kind == "cylinder") {
        object.kind = ObjectKind::kCylinder;
        keys = kCylinderObjectKeys;
      } else if (kind == "sphere") {
        object.kind = ObjectKind::kSphere;
        keys = kSphereObjectKeys;
      } else {
        object.kind = ObjectKind::kMesh;
        keys = kMeshObjectKeys;
      }
    }
    check_.Object(value, pointer, keys, "an object", kind_context);

    if (const Json* name =
            check_.Required(value, pointer, "name", " (every scene object needs a unique name)")) {
      const std::string name_pointer = pointer + "/name";
      if (auto text = check_.String(*name, name_pointer)) {
        if (text->find('/') != std::string::npos) {
          check_.Report(name_pointer,
                        "object names must not contain '/' (it separates object and link "
                        "in \"into\"), got " +
                            Quote(*text));
        } else {
          draft.name = *text;
          object.name = *text;
        }
      }
    }

    if (kinds.empty()) {
      check_.Report(pointer,
                    R"(an object needs one of "urdf", "box", "cylinder", "sphere" or "mesh")");
    } else if (kinds.size() > 1) {
      std::vector<std::string> quoted;
      for (const std::string& k : kinds) quoted.push_back(Quote(k));
      check_.Report(pointer, "an object has exactly one shape, but this one has " +
                                 JoinNames(quoted) + "; keep one");
    } else {
      ParseShape(value, pointer, &draft);
    }

    if (const Json* pose = Checker::Member(value, "pose")) {
      if (auto X_WO = check_.Pose(*pose, pointer + "/pose")) object.X_WO = *X_WO;
    }
    if (kinds.size() == 1 && object.kind == ObjectKind::kUrdf) {
      if (const Json* joints = Checker::Member(value, "joints")) {
        if (auto values = check_.NumberMap(*joints, pointer + "/joints")) draft.joints = *values;
      }
    }
    // Movable: URDF objects unless "fixed": true; primitives only with "movable": true.
    std::optional<bool> movable;
    std::optional<bool> fixed;
    if (const Json* m = Checker::Member(value, "movable"))
      movable = check_.Bool(*m, pointer + "/movable");
    if (const Json* f = Checker::Member(value, "fixed"))
      fixed = check_.Bool(*f, pointer + "/fixed");
    object.movable = object.kind == ObjectKind::kUrdf;
    if (movable && fixed && *movable == *fixed) {
      check_.Report(pointer + "/fixed",
                    std::string("\"movable\": ") + (*movable ? "true" : "false") +
                        " contradicts \"fixed\": " + (*fixed ? "true" : "false") +
                        "; keep one of them");
    } else if (movable) {
      object.movable = *movable;
    } else if (fixed) {
      object.movable = !*fixed;
    }
    if (const Json* containers = Checker::Member(value, "containers")) {
      ParseContainers(*containers, pointer + "/containers", &draft);
    }
    draft.valid = check_.problem_count() == before;
    return draft;
  }

  // --- Goals
  // ----------------------------------------------------------------------------------------

  void ParseContainers(const Json& value, const std::string& pointer, DraftObject* draft) {
    if (!value.is_object()) {
      check_.Report(
          pointer,
          R"(expected an object of link name → container ({"shelf": {"joint": ...}}), got )" +
              Describe(value));
      return;
    }
    for (auto it = value.begin(); it != value.end(); ++it) {
      const std::string p = PointerAppend(pointer, it.key());
      DraftContainer c;
      c.pointer = p;
      c.spec.link = it.key();
      const Json& spec = it.value();
      if (!check_.Object(spec, p, kContainerKeys, "a container (an object, {} for every default)"))
        continue;
      if (const Json* x = Checker::Member(spec, "joint")) {
        if (auto t = check_.String(*x, p + "/joint")) c.spec.joint = *t;
      }
      if (const Json* x = Checker::Member(spec, "handle")) {
        if (auto t = check_.String(*x, p + "/handle")) c.spec.handle = *t;
      }
      if (const Json* x = Checker::Member(spec, "grasp"))
        c.spec.X_HE = check_.Pose(*x, p + "/grasp");
      if (const Json* x = Checker::Member(spec, "closed"))
        c.spec.closed = check_.Number(*x, p + "/closed");
      if (const Json* x = Checker::Member(spec, "open"))
        c.spec.open = check_.Number(*x, p + "/open");
      if (const Json* x = Checker::Member(spec, "capacity")) {
        if (auto n = check_.Integer(*x, p + "/capacity", 0, kMaxCapacity))
          c.spec.capacity = static_cast<int>(*n);
      }
      if (const Json* x = Checker::Member(spec, "height")) {
        if (auto h = check_.NumberAtMost(*x, p + "/height", Bound::kPositive,
                                         planner::kMaxObjectSize, " m")) {
          c.spec.height = *h;
        }
      }
      draft->containers.push_back(std::move(c));
    }
  }

  void ParseGoals(const Json& goals) {
    if (!goals.is_array()) {
      check_.Report(
          "/goals",
          R"(expected an array of goal facts ([{"inside": ["toy", "cabinet/shelf"]}, ...]), got )" +
              Describe(goals));
      return;
    }
    if (goals.empty()) {
      check_.Report("/goals", "expected at least one goal fact (inside, on, joint, held or at)");
      return;
    }
    for (std::size_t i = 0; i < goals.size(); ++i)
      goals_.push_back(ParseGoal(goals[i], PointerAppend("/goals", i)));
  }

  // ["a", "b"]: two strings, or nullopt with the problem reported.
  std::optional<std::pair<std::string, std::string>> StringPair(const Json& value,
                                                                const std::string& pointer,
                                                                std::string_view what) {
    if (!value.is_array() || value.size() != 2 || !value[0].is_string() || !value[1].is_string()) {
      check_.Report(pointer, "expected " + std::string(what) + ", got " + Describe(value));
      return std::nullopt;
    }
    return std::make_pair(value[0].get<std::string>(), value[1].get<std::string>());
  }

  DraftGoal ParseGoal(const Json& value, const std::string& pointer) {
    DraftGoal draft;
    draft.pointer = pointer;
    std::vector<std::string> kinds;
    if (value.is_object()) {
      for (const std::string_view kind : kGoalKinds) {
        if (Checker::Member(value, kind) != nullptr) kinds.emplace_back(kind);
      }
    }
    const std::string expected =
        "a goal fact: an object with exactly one of \"inside\", \"on\", \"joint\", \"held\", "
        "\"at\"";
    if (!value.is_object()) {
      check_.Report(pointer, "expected " + expected + ", got " + Describe(value));
      return draft;
    }
    check_.Object(value, pointer, kGoalKinds, "a goal fact");  // unknown keys, each named
    if (kinds.size() > 1) {
      check_.Report(pointer, "expected " + expected + ", got " + std::to_string(kinds.size()) +
                                 " of them; write one fact per goal");
    } else if (value.empty()) {
      check_.Report(pointer, "expected " + expected + ", got an empty object");
    }
    if (kinds.size() != 1 || value.size() != 1) return draft;
    const std::string& kind = kinds[0];
    const std::string p = pointer + "/" + kind;
    draft.pointer = p;
    const Json& v = *Checker::Member(value, kind);
    planner::GoalFact fact;
    if (kind == "inside" || kind == "on") {
      fact.kind =
          kind == "inside" ? planner::GoalFact::Kind::kInside : planner::GoalFact::Kind::kOn;
      const auto pair = StringPair(
          v, p, kind == "inside" ? R"(["object", "container/link"])" : R"(["object", "support"])");
      if (!pair) return draft;
      fact.object = pair->first;
      const std::size_t slash = pair->second.find('/');
      fact.target_object = pair->second.substr(0, slash);
      if (slash != std::string::npos) fact.target_link = pair->second.substr(slash + 1);
      if (fact.target_object.empty() || (slash != std::string::npos && fact.target_link.empty())) {
        check_.Report(p + "/1",
                      R"(expected "object/link" (or just "object" for its root link), got )" +
                          Quote(pair->second));
        return draft;
      }
    } else if (kind == "joint") {
      fact.kind = planner::GoalFact::Kind::kJoint;
      if (!v.is_array() || v.size() != 2 || !v[0].is_string()) {
        check_.Report(p, R"(expected ["object/joint", value], got )" + Describe(v));
        return draft;
      }
      const std::string name = v[0].get<std::string>();
      const std::size_t slash = name.find('/');
      if (slash == std::string::npos || slash == 0 || slash + 1 == name.size()) {
        check_.Report(p + "/0", R"(expected "object/joint", got )" + Quote(name));
        return draft;
      }
      fact.object = name.substr(0, slash);
      fact.joint = name.substr(slash + 1);
      const auto x = check_.Number(v[1], p + "/1");
      if (!x) return draft;
      fact.value = *x;
    } else if (kind == "held") {
      fact.kind = planner::GoalFact::Kind::kHeld;
      const auto name = check_.String(v, p);
      if (!name) return draft;
      fact.object = *name;
    } else {
      fact.kind = planner::GoalFact::Kind::kAt;
      if (!check_.Object(v, p, kAtKeys, R"(an object {"base": pose})")) return draft;
      const Json* base = check_.Required(v, p, "base", " (the base pose to end at)");
      if (base == nullptr) return draft;
      const auto X = check_.Pose(*base, p + "/base");
      if (!X) return draft;
      fact.X_WB = *X;
    }
    draft.fact = fact;
    return draft;
  }

  void ParsePlaces(const Json& places) {
    if (!places.is_object()) {
      check_.Report("/places",
                    R"(expected an object of object name → place ({"toy": {"pose": ...}}), got )" +
                        Describe(places));
      return;
    }
    for (auto it = places.begin(); it != places.end(); ++it) {
      const std::string p = PointerAppend("/places", it.key());
      const Json& v = it.value();
      if (!check_.Object(
              v, p, kPlaceHintKeys,
              R"(a place ({"pose": ...} or {"region": {"min": [...], "max": [...]}}))")) {
        continue;
      }
      const std::size_t before = check_.problem_count();
      planner::PlaceHint hint;
      hint.object = it.key();
      const Json* pose = Checker::Member(v, "pose");
      const Json* region = Checker::Member(v, "region");
      if ((pose == nullptr) == (region == nullptr)) {
        check_.Report(p, R"(a place has exactly one of "pose" and "region")");
        continue;
      }
      if (pose != nullptr) hint.X_WO = check_.Pose(*pose, p + "/pose");
      if (region != nullptr && check_.Object(*region, p + "/region", kRegionKeys, "a region")) {
        const Json* lo =
            check_.Required(*region, p + "/region", "min", " (the lowest corner [x, y, z])");
        const Json* hi =
            check_.Required(*region, p + "/region", "max", " (the highest corner [x, y, z])");
        if (lo != nullptr) hint.region_min_W = check_.Vector3(*lo, p + "/region/min");
        if (hi != nullptr) hint.region_max_W = check_.Vector3(*hi, p + "/region/max");
        if (hint.region_min_W && hint.region_max_W &&
            !(hint.region_min_W->array() <= hint.region_max_W->array()).all()) {
          check_.Report(p + "/region", "\"min\" must be at most \"max\" in every component");
        }
      }
      if (auto tolerance = ParsePoseTolerance(v, p)) hint.tolerance = *tolerance;
      if (const Json* x = Checker::Member(v, "straight")) {
        if (auto flag = check_.Bool(*x, p + "/straight")) hint.straight = *flag;
      }
      if (check_.problem_count() == before) places_.emplace_back(p, hint);
    }
  }

  // After the models are loaded: names, links, joints and limits of the goals, places and
  // containers.
  void CheckGoals() {
    for (DraftObject& draft : objects_) {
      if (!draft.valid) continue;
      for (DraftContainer& c : draft.containers) CheckContainer(draft, &c);
    }
    std::map<std::string, std::string> placed;  // object -> pointer of its inside/on goal
    std::string held_pointer;
    for (DraftGoal& goal : goals_) {
      if (!goal.fact) continue;
      planner::GoalFact& fact = *goal.fact;
      bool known = false;
      switch (fact.kind) {
        case planner::GoalFact::Kind::kInside:
        case planner::GoalFact::Kind::kOn: {
          const DraftObject* object = FindObject(fact.object, goal.pointer + "/0", &known);
          if (object != nullptr) CheckFree(*object, goal.pointer + "/0");
          if (const DraftObject* target =
                  FindObject(fact.target_object, goal.pointer + "/1", &known)) {
            if (fact.target_object == fact.object) {
              check_.Report(goal.pointer + "/1", "an object cannot be inside or on itself");
            } else if (fact.target_link.empty()) {
              fact.target_link = RootLinkName(*target);
            } else {
              CheckLink(*target, fact.target_link, goal.pointer + "/1");
            }
          }
          const auto [it, inserted] = placed.emplace(fact.object, goal.pointer);
          if (!inserted) {
            check_.Report(goal.pointer, Quote(fact.object) + " already has a place in the goal (" +
                                            it->second + "); an object can be in one place only");
          }
          break;
        }
        case planner::GoalFact::Kind::kHeld:
          if (const DraftObject* object = FindObject(fact.object, goal.pointer, &known))
            CheckFree(*object, goal.pointer);
          if (!held_pointer.empty()) {
            check_.Report(goal.pointer, "only one thing can be held (also " + held_pointer + ")");
          }
          held_pointer = goal.pointer;
          break;
        case planner::GoalFact::Kind::kJoint:
          if (const DraftObject* object = FindObject(fact.object, goal.pointer + "/0", &known)) {
            if (object->object.kind != ObjectKind::kUrdf) {
              check_.Report(goal.pointer + "/0", Quote(fact.object) + " is a " +
                                                     planner::ObjectKindName(object->object.kind) +
                                                     " and has no joints");
            } else if (const Model* model = object->object.model.get()) {
              if (const Joint* joint = SettableJoint(*model, "object " + Quote(fact.object),
                                                     fact.joint, goal.pointer + "/0")) {
                CheckLimits(*joint, fact.value, goal.pointer + "/1");
              }
            }
          }
          break;
        case planner::GoalFact::Kind::kAt:
          break;
      }
    }
    for (auto& [pointer, hint] : places_) {
      bool known = false;
      FindObject(hint.object, pointer, &known);
      if (known && placed.count(hint.object) == 0) {
        check_.Report(pointer, "no \"inside\" or \"on\" goal places " + Quote(hint.object) +
                                   ", so this place is never used");
      }
    }
  }

  // A goal's object must be a movable object without joints (it is carried).
  void CheckFree(const DraftObject& object, const std::string& pointer) {
    const Model* model = object.object.model.get();
    if (!object.object.movable) {
      check_.Report(pointer, Quote(object.object.name) +
                                 " is fixed and cannot be carried (movable objects: " +
                                 JoinNames(ObjectNames(true)) + ")");
    } else if (model != nullptr && model->num_positions() > 0) {
      check_.Report(
          pointer, Quote(object.object.name) +
                       " has joints; goals carry objects without joints (operate its joints with a "
                       "\"joint\" goal)");
    }
  }

  void CheckContainer(const DraftObject& draft, DraftContainer* c) {
    if (!CheckLink(draft, c->spec.link, c->pointer)) return;
    const Model* model = draft.object.model.get();
    if (model == nullptr) return;
    const Joint* joint = nullptr;
    if (!c->spec.joint.empty()) {
      joint = SettableJoint(*model, "object " + Quote(draft.object.name), c->spec.joint,
                            c->pointer + "/joint");
    } else if (model->num_positions() == 1) {
      joint = &model->joint(model->position_joint(0));
    } else if (model->num_positions() > 1 &&
               (!c->spec.handle.empty() || c->spec.closed || c->spec.open)) {
      check_.Report(c->pointer, "object " + Quote(draft.object.name) + " has several joints (" +
                                    JoinNames(SettableJointNames(*model)) +
                                    "): name the one that closes it in \"joint\"");
    }
    if (!c->spec.handle.empty()) CheckLink(draft, c->spec.handle, c->pointer + "/handle");
    if (joint != nullptr) {
      if (c->spec.closed) CheckLimits(*joint, *c->spec.closed, c->pointer + "/closed");
      if (c->spec.open) CheckLimits(*joint, *c->spec.open, c->pointer + "/open");
      if (c->spec.closed && c->spec.open &&
          std::abs(*c->spec.open - *c->spec.closed) <= planner::kDefaultJointTolerance) {
        check_.Report(c->pointer + "/open",
                      "the open value must differ from the closed one by more than " +
                          FormatNumber(planner::kDefaultJointTolerance));
      }
    }
  }

  void ParseShape(const Json& value, const std::string& pointer, DraftObject* draft) {
    SceneObject& object = draft->object;
    switch (object.kind) {
      case ObjectKind::kUrdf: {
        const Json& urdf = *Checker::Member(value, "urdf");
        draft->path_pointer = pointer + "/urdf";
        if (auto path = check_.String(urdf, draft->path_pointer)) draft->written_path = *path;
        break;
      }
      case ObjectKind::kBox: {
        const std::string p = pointer + "/box";
        const Json& box = *Checker::Member(value, "box");
        if (!check_.Object(box, p, kBoxKeys, R"(a box ({"size": [x, y, z]}))")) break;
        if (const Json* size =
                check_.Required(box, p, "size", " (full extents [x, y, z] in metres)")) {
          if (auto s = check_.Vector3AtMost(*size, p + "/size", Bound::kPositive,
                                            planner::kMaxObjectSize, " m"))
            object.box_size = *s;
        }
        break;
      }
      case ObjectKind::kCylinder: {
        const std::string p = pointer + "/cylinder";
        const Json& cylinder = *Checker::Member(value, "cylinder");
        if (!check_.Object(cylinder, p, kCylinderKeys,
                           R"(a cylinder ({"radius": r, "length": l}))")) {
          break;
        }
        if (const Json* r = check_.Required(cylinder, p, "radius", " (metres)")) {
          if (auto x = check_.NumberAtMost(*r, p + "/radius", Bound::kPositive,
                                           planner::kMaxObjectSize, " m"))
            object.radius = *x;
        }
        if (const Json* l =
                check_.Required(cylinder, p, "length", " (metres, along the object's z axis)")) {
          if (auto x = check_.NumberAtMost(*l, p + "/length", Bound::kPositive,
                                           planner::kMaxObjectSize, " m"))
            object.length = *x;
        }
        break;
      }
      case ObjectKind::kSphere: {
        const std::string p = pointer + "/sphere";
        const Json& sphere = *Checker::Member(value, "sphere");
        if (!check_.Object(sphere, p, kSphereKeys, R"(a sphere ({"radius": r}))")) break;
        if (const Json* r = check_.Required(sphere, p, "radius", " (metres)")) {
          if (auto x = check_.NumberAtMost(*r, p + "/radius", Bound::kPositive,
                                           planner::kMaxObjectSize, " m"))
            object.radius = *x;
        }
        break;
      }
      case ObjectKind::kMesh: {
        const std::string p = pointer + "/mesh";
        const Json& mesh = *Checker::Member(value, "mesh");
        if (!check_.Object(mesh, p, kMeshKeys, R"(a mesh ({"file": "path", "scale": [x, y, z]}))"))
          break;
        if (const Json* file = check_.Required(mesh, p, "file", " (an STL, OBJ or DAE file)")) {
          draft->path_pointer = p + "/file";
          if (auto path = check_.String(*file, draft->path_pointer)) draft->written_path = *path;
        }
        if (const Json* scale = Checker::Member(mesh, "scale")) {
          if (auto s = check_.Vector3AtMost(*scale, p + "/scale", Bound::kPositive,
                                            planner::kMaxMeshScale))
            object.mesh_scale = *s;
        }
        break;
      }
    }
  }

  void ParseSteps(const Json& steps) {
    if (!steps.is_array()) {
      check_.Report("/steps", "expected an array of steps, got " + Describe(steps));
      return;
    }
    for (std::size_t i = 0; i < steps.size(); ++i) {
      steps_.push_back(ParseStep(steps[i], PointerAppend("/steps", i)));
    }
  }

  std::optional<planner::PoseTolerance> ParsePoseTolerance(const Json& step,
                                                           const std::string& pointer) {
    planner::PoseTolerance tolerance;
    const Json* value = Checker::Member(step, "tolerance");
    if (value == nullptr) return tolerance;
    const std::string p = pointer + "/tolerance";
    if (!check_.Object(*value, p, kToleranceKeys,
                       R"(a pose tolerance ({"position": metres, "orientation": radians}))")) {
      return std::nullopt;
    }
    const std::size_t before = check_.problem_count();
    if (const Json* position = Checker::Member(*value, "position")) {
      if (auto x = check_.Number(*position, p + "/position", Bound::kPositive))
        tolerance.position = *x;
    }
    if (const Json* orientation = Checker::Member(*value, "orientation")) {
      if (auto x = check_.Number(*orientation, p + "/orientation", Bound::kPositive)) {
        tolerance.orientation = *x;
      }
    }
    if (check_.problem_count() != before) return std::nullopt;
    return tolerance;
  }

  DraftStep ParseStep(const Json& value, const std::string& pointer) {
    DraftStep draft;
    draft.pointer = pointer;
    if (!value.is_object()) {
      check_.Report(pointer, R"(expected a step object ({"action": ...}), got )" + Describe(value));
      return draft;
    }
    const Json* action = check_.Required(value, pointer, "action",
                                         " (one of goto, pick, place, move_joint, release)");
    if (action == nullptr) return draft;  // Without an action there is no list of valid keys.
    const auto name = check_.Enum(*action, pointer + "/action", kActions, "action", "actions");
    if (!name) return draft;
    draft.action = *name;
    const std::string key_context = " for action " + Quote(*name);
    const std::size_t before = check_.problem_count();
    if (*name == "goto") {
      check_.Object(value, pointer, kGotoKeys, "", key_context);
      planner::GotoStep step;
      if (const Json* base = Checker::Member(value, "base"))
        step.X_WB = check_.Pose(*base, pointer + "/base");
      if (const Json* ee = Checker::Member(value, "ee"))
        step.X_WE = check_.Pose(*ee, pointer + "/ee");
      if (Checker::Member(value, "base") == nullptr && Checker::Member(value, "ee") == nullptr) {
        check_.Report(pointer, R"("goto" needs a "base" pose, an "ee" pose, or both)");
      }
      if (auto tolerance = ParsePoseTolerance(value, pointer)) step.tolerance = *tolerance;
      if (check_.problem_count() == before) draft.step = step;
    } else if (*name == "pick") {
      check_.Object(value, pointer, kPickKeys, "", key_context);
      planner::PickStep step;
      if (const Json* object =
              check_.Required(value, pointer, "object", " (the name of a scene object)")) {
        if (auto text = check_.String(*object, pointer + "/object")) step.object = *text;
      }
      if (const Json* link = Checker::Member(value, "link")) {
        if (auto text = check_.String(*link, pointer + "/link")) step.link = *text;
      }
      if (const Json* grasp = Checker::Member(value, "grasp"))
        step.X_LE = check_.Pose(*grasp, pointer + "/grasp");
      if (check_.problem_count() == before) draft.step = step;
    } else if (*name == "place") {
      check_.Object(value, pointer, kPlaceKeys, "", key_context);
      planner::PlaceStep step;
      if (const Json* object = check_.Required(value, pointer, "object", " (the held object)")) {
        if (auto text = check_.String(*object, pointer + "/object")) step.object = *text;
      }
      if (const Json* pose =
              check_.Required(value, pointer, "pose", " (the target pose of the object)")) {
        if (auto X_WO = check_.Pose(*pose, pointer + "/pose")) step.X_WO = *X_WO;
      }
      if (auto tolerance = ParsePoseTolerance(value, pointer)) step.tolerance = *tolerance;
      if (const Json* release = Checker::Member(value, "release")) {
        if (auto flag = check_.Bool(*release, pointer + "/release")) {
          step.release = *flag;
          draft.release = *flag;
        }
      } else {
        draft.release = true;
      }
      if (const Json* straight = Checker::Member(value, "straight")) {
        if (auto flag = check_.Bool(*straight, pointer + "/straight")) step.straight = *flag;
      }
      if (const Json* into = Checker::Member(value, "into")) {
        const std::string p = pointer + "/into";
        if (auto text = check_.String(*into, p)) {
          const std::size_t slash = text->find('/');
          step.into_object = text->substr(0, slash);
          if (slash != std::string::npos) step.into_link = text->substr(slash + 1);
          if (step.into_object->empty() || (step.into_link && step.into_link->empty())) {
            check_.Report(p,
                          R"(expected "object/link" (or just "object" for its root link), got )" +
                              Quote(*text));
          }
        }
        if (draft.release == false) {
          check_.Report(p,
                        R"("into" is the parent after the release, so it needs "release": true)");
        }
      }
      if (check_.problem_count() == before) draft.step = step;
    } else if (*name == "move_joint") {
      check_.Object(value, pointer, kMoveJointKeys, "", key_context);
      planner::MoveJointStep step;
      if (const Json* object =
              check_.Required(value, pointer, "object", " (the held articulated object)")) {
        if (auto text = check_.String(*object, pointer + "/object")) step.object = *text;
      }
      if (const Json* joint =
              check_.Required(value, pointer, "joint", " (a joint of the object)")) {
        if (auto text = check_.String(*joint, pointer + "/joint")) step.joint = *text;
      }
      if (const Json* to =
              check_.Required(value, pointer, "to", " (the joint's target value, rad or m)")) {
        if (auto x = check_.Number(*to, pointer + "/to")) step.to = *x;
      }
      if (const Json* tolerance = Checker::Member(value, "tolerance")) {
        if (auto x = check_.Number(*tolerance, pointer + "/tolerance", Bound::kPositive))
          step.tolerance = *x;
      }
      if (check_.problem_count() == before) draft.step = step;
    } else {
      check_.Object(value, pointer, kReleaseKeys, "", key_context);
      planner::ReleaseStep step;
      if (const Json* retreat = Checker::Member(value, "retreat")) {
        if (auto x = check_.Number(*retreat, pointer + "/retreat", Bound::kNonNegative))
          step.retreat = *x;
      }
      if (check_.problem_count() == before) draft.step = step;
    }
    return draft;
  }

  void ParsePlanner(const Json& value) {
    if (!check_.Object(value, "/planner", kPlannerKeys)) return;
    planner::PlannerOptions& options = task_.planner;
    if (const Json* x = Checker::Member(value, "seed")) {
      if (auto seed = check_.Integer(*x, "/planner/seed", 0, kMaxSeed)) {
        options.seed = static_cast<std::uint32_t>(*seed);
      }
    }
    if (const Json* x = Checker::Member(value, "sampler")) {
      if (auto name =
              check_.Enum(*x, "/planner/sampler", planner::kSamplerNames, "sampler", "samplers")) {
        options.sampler = *name;
      }
    }
    if (const Json* x = Checker::Member(value, "sampling_time_s")) {
      if (auto t = check_.NumberAtMost(*x, "/planner/sampling_time_s", Bound::kPositive,
                                       planner::kMaxSamplingTime, " s"))
        options.sampling_time_s = *t;
    }
    if (const Json* x = Checker::Member(value, "optimizer")) {
      if (auto name = check_.Enum(*x, "/planner/optimizer", planner::kOptimizerNames, "optimizer",
                                  "optimizers")) {
        options.optimizer = *name;
      }
    }
    if (const Json* x = Checker::Member(value, "waypoints")) {
      if (auto n = check_.Integer(*x, "/planner/waypoints", 2, planner::kMaxWaypoints)) {
        options.waypoints = static_cast<int>(*n);
      }
    }
    if (const Json* x = Checker::Member(value, "time_limit_s")) {
      if (auto t = check_.NumberAtMost(*x, "/planner/time_limit_s", Bound::kPositive,
                                       planner::kMaxTimeLimit, " s"))
        options.time_limit_s = *t;
    }
    if (const Json* x = Checker::Member(value, "safety_distance")) {
      if (auto d = check_.NumberAtMost(*x, "/planner/safety_distance", Bound::kNonNegative,
                                       planner::kMaxSafetyDistance, " m")) {
        options.safety_distance = *d;
      }
    }
    if (const Json* x = Checker::Member(value, "velocity_weight")) {
      if (auto w = check_.NumberAtMost(*x, "/planner/velocity_weight", Bound::kNonNegative,
                                       planner::kMaxCostWeight)) {
        options.velocity_weight = *w;
      }
    }
    if (const Json* x = Checker::Member(value, "acceleration_weight")) {
      if (auto w = check_.NumberAtMost(*x, "/planner/acceleration_weight", Bound::kNonNegative,
                                       planner::kMaxCostWeight)) {
        options.acceleration_weight = *w;
      }
    }
    if (const Json* x = Checker::Member(value, "mode")) {
      if (auto mode =
              check_.Enum(*x, "/planner/mode", planner::kPlanningModeNames, "mode", "modes")) {
        options.mode = *mode;
      }
    }
    if (const Json* x = Checker::Member(value, "symbolic_search")) {
      if (auto name = check_.Enum(*x, "/planner/symbolic_search", planner::kSymbolicSearchNames,
                                  "symbolic search", "searches")) {
        options.symbolic_search = *name;
      }
    }
    if (const Json* x = Checker::Member(value, "goal_attempts")) {
      if (auto n = check_.Integer(*x, "/planner/goal_attempts", 1, planner::kMaxGoalAttempts)) {
        options.goal_attempts = static_cast<int>(*n);
      }
    }
    if (const Json* x = Checker::Member(value, "workspace")) ParseWorkspace(*x);
  }

  // planner.workspace: {"min": [x, y, z], "max": [x, y, z]}, min < max on every axis.
  void ParseWorkspace(const Json& value) {
    const std::string p = "/planner/workspace";
    if (!check_.Object(value, p, kWorkspaceKeys, R"(a box ({"min": [x, y, z], "max": [x, y, z]}))"))
      return;
    std::optional<Eigen::Vector3d> corner[2];
    const char* kCorners[] = {"min", "max"};
    for (int c = 0; c < 2; ++c) {
      const Json* v =
          check_.Required(value, p, kCorners[c], " (a corner [x, y, z] of the box, metres)");
      if (v == nullptr) continue;
      const std::string pc = p + "/" + kCorners[c];
      if (auto xyz = check_.Vector3(*v, pc)) {
        bool ok = true;
        for (int i = 0; i < 3; ++i) {
          if (std::abs((*xyz)[i]) > planner::kMaxWorkspaceCoordinate) {
            check_.Report(PointerAppend(pc, static_cast<std::size_t>(i)),
                          "expected a coordinate within ±" +
                              FormatNumber(planner::kMaxWorkspaceCoordinate) + " m, got " +
                              FormatNumber((*xyz)[i]));
            ok = false;
          }
        }
        if (ok) corner[c] = *xyz;
      }
    }
    if (!corner[0] || !corner[1]) return;
    bool ok = true;
    for (int i = 0; i < 3; ++i) {
      if (!((*corner[0])[i] < (*corner[1])[i])) {
        check_.Report(PointerAppend(p + "/max", static_cast<std::size_t>(i)),
                      "expected max above min on every axis, got max " +
                          FormatNumber((*corner[1])[i]) + " <= min " +
                          FormatNumber((*corner[0])[i]) + " on " + std::string(1, "xyz"[i]));
        ok = false;
      }
    }
    if (ok) task_.planner.workspace = planner::WorkspaceBox{*corner[0], *corner[1]};
  }

  // An explicit workspace contains the start, every object's origin and every goal position.
  void CheckWorkspace(const Task& task) {
    if (!task.planner.workspace) return;
    const planner::WorkspaceBox& box = *task.planner.workspace;
    using Source = planner::WorkspacePoint::Source;
    for (const planner::WorkspacePoint& point : planner::WorkspacePoints(task)) {
      if (box.Contains(point.p_W)) continue;
      std::string pointer, what;
      const std::size_t i = static_cast<std::size_t>(std::max(point.index, 0));
      switch (point.source) {
        case Source::kStart:
          pointer = "/start/base";
          what = "the start base position";
          break;
        case Source::kObject:
          pointer = PointerAppend("/scene", i) + "/pose";
          what = "object " + Quote(task.scene[i].name);
          break;
        case Source::kGotoBase:
          pointer = PointerAppend("/steps", i) + "/base";
          what = "the base goal";
          break;
        case Source::kGotoEndEffector:
          pointer = PointerAppend("/steps", i) + "/ee";
          what = "the end-effector goal";
          break;
        case Source::kPlaceTarget:
          pointer = PointerAppend("/steps", i) + "/pose";
          what = "the place target";
          break;
      }
      auto vec = [](const Eigen::Vector3d& v) {
        return "[" + FormatNumber(v.x()) + ", " + FormatNumber(v.y()) + ", " + FormatNumber(v.z()) +
               "]";
      };
      check_.Report(pointer, what + " at " + vec(point.p_W) +
                                 " is outside planner.workspace (min " + vec(box.min_W) + ", max " +
                                 vec(box.max_W) + "); widen the workspace or move it inside");
    }
  }

  void ParseSimulation(const Json& value) {
    if (!check_.Object(value, "/simulation", kSimulationKeys)) return;
    planner::SimulationOptions& options = task_.simulation;
    if (const Json* x = Checker::Member(value, "seed")) {
      if (auto seed = check_.Integer(*x, "/simulation/seed", 0, kMaxSeed)) {
        options.seed = static_cast<std::uint32_t>(*seed);
      }
    }
    if (const Json* x = Checker::Member(value, "duration_margin_s")) {
      if (auto t = check_.NumberIn(*x, "/simulation/duration_margin_s", 0.0,
                                   planner::kMaxDurationMargin, " s")) {
        options.duration_margin_s = *t;
      }
    }
    if (const Json* x = Checker::Member(value, "noise")) {
      if (auto flag = check_.Bool(*x, "/simulation/noise")) options.noise = *flag;
    }
    if (const Json* x = Checker::Member(value, "delay_s")) {
      if (auto t = check_.NumberAtMost(*x, "/simulation/delay_s", Bound::kNonNegative,
                                       planner::kMaxDelay, " s"))
        options.delay_s = *t;
    }
    if (const Json* x = Checker::Member(value, "wind")) {
      if (auto f =
              check_.Vector3AtMost(*x, "/simulation/wind", Bound::kAny, planner::kMaxWind, " N")) {
        if ((-*f).maxCoeff() > planner::kMaxWind) {
          for (int i = 0; i < 3; ++i) {
            if (-(*f)(i) > planner::kMaxWind) {
              check_.Report(PointerAppend("/simulation/wind", static_cast<std::size_t>(i)),
                            "must be at least -" + FormatNumber(planner::kMaxWind) + " N, got " +
                                FormatNumber((*f)(i)));
            }
          }
        } else {
          options.wind_W = *f;
        }
      }
    }
    if (const Json* x = Checker::Member(value, "physics_step_s")) {
      if (auto t = check_.NumberIn(*x, "/simulation/physics_step_s", planner::kMinPhysicsStep,
                                   planner::kMaxPhysicsStep, " s")) {
        options.physics_step_s = *t;
      }
    }
    if (const Json* x = Checker::Member(value, "allocation")) {
      if (auto method = check_.Enum(*x, "/simulation/allocation", planner::kAllocationMethodNames,
                                    "allocation method", "methods")) {
        options.allocation = *method;
      }
    }
    if (const Json* x = Checker::Member(value, "downwash")) {
      if (auto flag = check_.Bool(*x, "/simulation/downwash")) options.downwash = *flag;
    }
    if (const Json* x = Checker::Member(value, "wind_velocity")) ParseWindVelocity(*x);
    if (const Json* x = Checker::Member(value, "mismatch")) ParseMismatch(*x);
    if (const Json* x = Checker::Member(value, "degraded_generator")) {
      const std::string pointer = "/simulation/degraded_generator";
      if (check_.Object(*x, pointer, kDegradedGeneratorKeys)) {
        planner::DegradedGenerator degraded;
        bool ok = true;
        if (const Json* index = check_.Required(*x, pointer, "index", " (the generator, 0..3)")) {
          const auto i =
              check_.Integer(*index, pointer + "/index", 0, planner::kNumThrustGenerators - 1);
          ok = ok && i.has_value();
          if (i) degraded.index = static_cast<int>(*i);
        } else {
          ok = false;
        }
        if (const Json* scale = check_.Required(*x, pointer, "thrust_scale")) {
          const auto t = check_.NumberIn(*scale, pointer + "/thrust_scale", 0.0, 1.0);
          ok = ok && t.has_value();
          if (t) degraded.thrust_scale = *t;
        } else {
          ok = false;
        }
        if (ok) options.degraded_generator = degraded;
      }
    }
    if (const Json* x = Checker::Member(value, "noise_scale")) {
      if (auto f = check_.NumberIn(*x, "/simulation/noise_scale", 0.0, planner::kMaxNoiseScale)) {
        options.noise_scale = *f;
      }
    }
    if (const Json* x = Checker::Member(value, "faults")) ParseFaults(*x);
  }

  void ParseFaults(const Json& value) {
    const std::string pointer = "/simulation/faults";
    if (!value.is_array()) {
      check_.Report(pointer, "expected an array of faults, got " + Describe(value));
      return;
    }
    if (value.size() > static_cast<std::size_t>(planner::kMaxFaults)) {
      check_.Report(pointer, "at most " + std::to_string(planner::kMaxFaults) + " faults, got " +
                                 std::to_string(value.size()));
      return;
    }
    for (std::size_t i = 0; i < value.size(); ++i) {
      const std::string at = PointerAppend(pointer, i);
      if (auto fault = ParseFault(value[i], at)) faults_.push_back({*fault, at});
    }
  }

  // The faults' objects and joints against the scene (once the models are loaded).
  void CheckFaults() {
    using planner::FaultType;
    for (const auto& [fault, pointer] : faults_) {
      const std::size_t before = check_.problem_count();
      if (!fault.object.empty()) {
        bool known = false;
        const DraftObject* object = FindObject(fault.object, pointer + "/object", &known);
        if (object) CheckFaultObject(fault, *object, pointer);
      }
      if (check_.problem_count() == before) task_.simulation.faults.push_back(fault);
    }
  }

  void CheckFaultObject(const planner::Fault& fault, const DraftObject& object,
                        const std::string& pointer) {
    using planner::FaultType;
    const Model* model = object.object.model.get();
    const bool articulated = model && model->num_positions() > 0;
    switch (fault.type) {
      case FaultType::kObjectPoseOffset:
        if (!object.object.movable || articulated) {
          check_.Report(
              pointer + "/object",
              Quote(fault.object) + " is not a free movable object; only those can be displaced");
        }
        break;
      case FaultType::kObjectJointValue:
      case FaultType::kJointFriction: {
        if (object.object.kind != ObjectKind::kUrdf || !model) {
          check_.Report(pointer + "/object", Quote(fault.object) + " has no joints");
          break;
        }
        const Joint* joint =
            SettableJoint(*model, "object " + Quote(fault.object), fault.joint, pointer + "/joint");
        if (joint && fault.type == FaultType::kObjectJointValue)
          CheckLimits(*joint, fault.value, pointer + "/value");
        if (joint && !object.object.movable) {
          check_.Report(pointer + "/object",
                        Quote(fault.object) + " is fixed: its joints are not simulated");
        }
        break;
      }
      case FaultType::kObjectMass:
        if (!object.object.movable) {
          check_.Report(
              pointer + "/object",
              Quote(fault.object) + " is fixed (not simulated as a body); its mass does nothing");
        }
        break;
      case FaultType::kGripForce:
      case FaultType::kWindGust:
        break;
    }
  }

  // One fault; nullopt (with the problems reported) when it is not valid.
  std::optional<planner::Fault> ParseFault(const Json& value, const std::string& pointer) {
    if (!value.is_object()) {
      check_.Report(
          pointer,
          "expected a fault object ({\"type\": ..., \"at_s\" or \"before_step\": ...}), got " +
              Describe(value));
      return std::nullopt;
    }
    const std::size_t before = check_.problem_count();
    planner::Fault fault;
    const Json* type = check_.Required(value, pointer, "type", " (one of the fault types)");
    if (type == nullptr) return std::nullopt;
    const auto name =
        check_.Enum(*type, pointer + "/type", planner::kFaultTypeNames, "fault type", "types");
    if (!name) return std::nullopt;
    for (std::size_t t = 0; t < planner::kFaultTypeNames.size(); ++t) {
      if (planner::kFaultTypeNames[t] == *name) fault.type = static_cast<planner::FaultType>(t);
    }
    using planner::FaultType;
    switch (fault.type) {
      case FaultType::kObjectPoseOffset:
        check_.Object(value, pointer, kFaultPoseKeys);
        break;
      case FaultType::kObjectJointValue:
        check_.Object(value, pointer, kFaultJointValueKeys);
        break;
      case FaultType::kJointFriction:
        check_.Object(value, pointer, kFaultFrictionKeys);
        break;
      case FaultType::kGripForce:
        check_.Object(value, pointer, kFaultGripKeys);
        break;
      case FaultType::kWindGust:
        check_.Object(value, pointer, kFaultGustKeys);
        break;
      case FaultType::kObjectMass:
        check_.Object(value, pointer, kFaultMassKeys);
        break;
    }
    // The trigger: exactly one of at_s and before_step.
    const Json* at = Checker::Member(value, "at_s");
    const Json* step = Checker::Member(value, "before_step");
    if ((at == nullptr) == (step == nullptr)) {
      check_.Report(pointer,
                    "give exactly one trigger: \"at_s\" (simulated seconds) or \"before_step\" (a "
                    "step index)");
    }
    if (at) {
      if (auto t = check_.NumberIn(*at, pointer + "/at_s", 0.0, planner::kMaxGustTime, " s"))
        fault.at_s = *t;
    }
    if (step) {
      const std::int64_t last =
          steps_.empty() ? 1000 : static_cast<std::int64_t>(steps_.size()) - 1;
      if (auto k = check_.Integer(*step, pointer + "/before_step", 0, last)) {
        fault.before_step = static_cast<int>(*k);
      }
    }
    const bool needs_object =
        fault.type != FaultType::kGripForce && fault.type != FaultType::kWindGust;
    if (needs_object) {
      if (const Json* o = check_.Required(value, pointer, "object", " (a scene object)")) {
        if (auto text = check_.String(*o, pointer + "/object")) fault.object = *text;
      }
    }
    auto required_number = [&](std::string_view key, double lower, double upper,
                               std::string_view unit, double* out) {
      if (const Json* x = check_.Required(value, pointer, key)) {
        if (auto v = check_.NumberIn(*x, pointer + "/" + std::string(key), lower, upper, unit))
          *out = *v;
      }
    };
    switch (fault.type) {
      case FaultType::kObjectPoseOffset: {
        if (const Json* x = Checker::Member(value, "translation_m")) {
          if (auto v =
                  check_.Vector3In(*x, pointer + "/translation_m", -planner::kMaxFaultTranslation,
                                   planner::kMaxFaultTranslation, " m")) {
            fault.translation_m = *v;
          }
        }
        NumberMember(value, pointer, "yaw_rad", -M_PI, M_PI, " rad", &fault.yaw_rad);
        break;
      }
      case FaultType::kObjectJointValue:
      case FaultType::kJointFriction: {
        std::string joint_pointer = pointer + "/joint";
        if (const Json* j = check_.Required(value, pointer, "joint", " (a joint of the object)")) {
          if (auto text = check_.String(*j, joint_pointer)) fault.joint = *text;
        }
        if (fault.type == FaultType::kObjectJointValue) {
          if (const Json* x =
                  check_.Required(value, pointer, "value", " (the joint's new value)")) {
            if (auto v = check_.Number(*x, pointer + "/value")) fault.value = *v;
          }
        } else {
          NumberMember(value, pointer, "friction_scale", 0.0, planner::kMaxFaultScale, "",
                       &fault.friction_scale);
          NumberMember(value, pointer, "damping_scale", 0.0, planner::kMaxFaultScale, "",
                       &fault.damping_scale);
        }
        break;
      }
      case FaultType::kGripForce:
        required_number("scale", 0.0, 1.0, "", &fault.scale);
        if (const Json* d = Checker::Member(value, "duration_s")) {
          if (auto t = check_.NumberAtMost(*d, pointer + "/duration_s", Bound::kPositive,
                                           planner::kMaxGustTime, " s")) {
            fault.duration_s = *t;
          }
        }
        break;
      case FaultType::kWindGust:
        required_number("amplitude_m_s", 0.0, planner::kMaxWindSpeed, " m/s", &fault.amplitude_m_s);
        if (const Json* d = Checker::Member(value, "duration_s")) {
          if (auto t = check_.NumberAtMost(*d, pointer + "/duration_s", Bound::kPositive,
                                           planner::kMaxGustTime, " s")) {
            fault.duration_s = *t;
          }
        }
        if (const Json* d = Checker::Member(value, "direction")) {
          if (auto v = check_.Vector3(*d, pointer + "/direction")) {
            if (v->norm() > 1e-9 && std::isfinite(v->norm())) {
              fault.direction_W = v->normalized();
            } else {
              check_.Report(pointer + "/direction", "must not be a zero vector");
            }
          }
        }
        break;
      case FaultType::kObjectMass:
        required_number("scale", planner::kMinMismatchScale, planner::kMaxFaultScale, "",
                        &fault.scale);
        break;
    }
    if (check_.problem_count() != before) return std::nullopt;
    return fault;
  }

  // A number member `key` of `object` in [lower, upper] into *out (unchanged when absent or bad).
  void NumberMember(const Json& object, const std::string& pointer, std::string_view key,
                    double lower, double upper, std::string_view unit, double* out) {
    if (const Json* x = Checker::Member(object, key)) {
      if (auto v = check_.NumberIn(*x, pointer + "/" + std::string(key), lower, upper, unit))
        *out = *v;
    }
  }

  void ParseWindVelocity(const Json& value) {
    const std::string pointer = "/simulation/wind_velocity";
    if (!check_.Object(value, pointer, kWindVelocityKeys)) return;
    planner::WindVelocity& wind = task_.simulation.wind_velocity.emplace();
    if (const Json* x = Checker::Member(value, "mean_m_s")) {
      if (auto v = check_.Vector3In(*x, pointer + "/mean_m_s", -planner::kMaxWindSpeed,
                                    planner::kMaxWindSpeed, " m/s")) {
        wind.mean_W = *v;
      }
    }
    if (const Json* x = Checker::Member(value, "gust")) {
      const std::string gp = pointer + "/gust";
      if (check_.Object(*x, gp, kGustKeys)) {
        planner::WindGust& gust = wind.gust.emplace();
        NumberMember(*x, gp, "start_s", 0.0, planner::kMaxGustTime, " s", &gust.start_s);
        if (const Json* d = Checker::Member(*x, "duration_s")) {
          if (auto t = check_.NumberAtMost(*d, gp + "/duration_s", Bound::kPositive,
                                           planner::kMaxGustTime, " s")) {
            gust.duration_s = *t;
          }
        }
        NumberMember(*x, gp, "amplitude_m_s", 0.0, planner::kMaxWindSpeed, " m/s",
                     &gust.amplitude_m_s);
        if (const Json* d = Checker::Member(*x, "direction")) {
          if (auto v = check_.Vector3(*d, gp + "/direction")) {
            if (v->norm() > 1e-9 && std::isfinite(v->norm())) {
              gust.direction_W = v->normalized();
            } else {
              check_.Report(gp + "/direction", "must not be a zero vector");
            }
          }
        }
      }
    }
    if (const Json* x = Checker::Member(value, "turbulence")) {
      const std::string tp = pointer + "/turbulence";
      if (check_.Object(*x, tp, kTurbulenceKeys)) {
        planner::WindTurbulence& turbulence = wind.turbulence.emplace();
        if (const Json* v = Checker::Member(*x, "sigma_m_s")) {
          if (auto s =
                  check_.Vector3In(*v, tp + "/sigma_m_s", 0.0, planner::kMaxWindSpeed, " m/s")) {
            turbulence.sigma_m_s = *s;
          }
        }
        if (const Json* v = Checker::Member(*x, "length_scale_m")) {
          if (auto l = check_.Vector3AtMost(*v, tp + "/length_scale_m", Bound::kPositive,
                                            planner::kMaxTurbulenceLength, " m")) {
            turbulence.length_scale_m = *l;
          }
        }
        if (const Json* v = Checker::Member(*x, "airspeed_m_s")) {
          if (auto a = check_.NumberAtMost(*v, tp + "/airspeed_m_s", Bound::kPositive,
                                           planner::kMaxWindSpeed, " m/s")) {
            turbulence.airspeed_m_s = *a;
          }
        }
        if (const Json* v = Checker::Member(*x, "seed")) {
          if (auto seed = check_.Integer(*v, tp + "/seed", 0, kMaxSeed)) {
            turbulence.seed = static_cast<std::uint32_t>(*seed);
          }
        }
      }
    }
  }

  void ParseMismatch(const Json& value) {
    const std::string pointer = "/simulation/mismatch";
    if (!check_.Object(value, pointer, kMismatchKeys)) return;
    planner::ModelMismatch& m = task_.simulation.mismatch;
    const double lo = planner::kMinMismatchScale, hi = planner::kMaxMismatchScale;
    NumberMember(value, pointer, "mass_scale", lo, hi, "", &m.mass_scale);
    NumberMember(value, pointer, "inertia_scale", lo, hi, "", &m.inertia_scale);
    if (const Json* x = Checker::Member(value, "com_offset_m")) {
      if (auto v = check_.Vector3In(*x, pointer + "/com_offset_m", -planner::kMaxComOffset,
                                    planner::kMaxComOffset, " m")) {
        m.com_offset_B = *v;
      }
    }
    NumberMember(value, pointer, "thrust_scale", lo, hi, "", &m.thrust_scale);
    NumberMember(value, pointer, "drag_torque_scale", 0.0, hi, "", &m.drag_torque_scale);
    NumberMember(value, pointer, "motor_time_constant_scale", lo, hi, "",
                 &m.motor_time_constant_scale);
    if (Checker::Member(value, "gimbal_rate_scale")) {
      double scale = 1.0;
      const std::size_t before = check_.problem_count();
      NumberMember(value, pointer, "gimbal_rate_scale", lo, hi, "", &scale);
      if (check_.problem_count() == before) m.gimbal_rate_scale = scale;
    }
  }

  // --- Paths and models
  // -----------------------------------------------------------------------------

  void ResolvePaths() {
    if (robot_valid_ && !robot_written_.empty()) {
      const PathResolution resolved = ResolveTaskPath(robot_written_, context_);
      if (resolved.ok()) {
        task_.robot.urdf_path = resolved.path;
        robot_path_ok_ = true;
      } else if (!task_.robot.builtin_name.empty()) {
        check_.Report(robot_pointer_, "the built-in robot " + Quote(task_.robot.builtin_name) +
                                          " is not installed: " + resolved.error +
                                          " (set UAMP_DATA_DIR to uamp's data folder)");
      } else {
        check_.Report(robot_pointer_, resolved.error);
      }
    }
    for (DraftObject& draft : objects_) {
      if (draft.written_path.empty()) continue;
      const PathResolution resolved = ResolveTaskPath(draft.written_path, context_);
      if (!resolved.ok()) {
        check_.Report(draft.path_pointer, resolved.error);
        draft.valid = false;
        continue;
      }
      draft.path_ok = true;
      if (draft.object.kind == ObjectKind::kUrdf) {
        draft.object.urdf_path = resolved.path;
      } else {
        draft.object.mesh_path = resolved.path;
      }
    }
  }

  std::shared_ptr<const planner::UrdfImport> Load(const std::string& path,
                                                  const std::string& written,
                                                  const std::string& pointer) {
    try {
      std::shared_ptr<const planner::UrdfImport> imported = load_model_(path);
      if (imported == nullptr || imported->model == nullptr) {
        throw std::runtime_error("the importer returned no model");
      }
      for (const std::string& warning : imported->warnings)
        warnings_->push_back({pointer, warning});
      return imported;
    } catch (const planner::UrdfError& error) {
      // Name the place in the file, not the file's resolved path (the user knows which file; the
      // server's folders stay private).
      std::string where;
      if (error.line() > 0) where += "line " + std::to_string(error.line()) + ": ";
      if (!error.element().empty()) where += error.element() + ": ";
      check_.Report(pointer, "cannot import " + Quote(written) + ": " + where + error.problem());
    } catch (const std::exception& error) {
      check_.Report(pointer, "cannot import " + Quote(written) + ": " + error.what());
    }
    return nullptr;
  }

  void LoadModels() {
    if (robot_path_ok_) {
      if (auto imported = Load(task_.robot.urdf_path, robot_written_, robot_pointer_)) {
        task_.robot.model = imported->model;
        robot_declaration_ = imported->robot;
      }
    }
    for (DraftObject& draft : objects_) {
      if (!draft.path_ok) continue;
      if (draft.object.kind == ObjectKind::kMesh) {
        if (draft.valid) LoadSceneMesh(&draft);
        continue;
      }
      if (auto imported = Load(draft.object.urdf_path, draft.written_path, draft.path_pointer)) {
        draft.object.model = imported->model;
      } else {
        draft.valid = false;
      }
    }
  }

  void LoadSceneMesh(DraftObject* draft) {
    try {
      draft->object.mesh = planner::LoadMesh(draft->object.mesh_path, draft->object.mesh_scale);
    } catch (const std::exception& error) {
      // MeshError messages name the resolved file ("... '<path>': <reason>"); the document's path
      // is already in the message, so keep the reason only.
      std::string reason = error.what();
      const std::string named = "'" + draft->object.mesh_path + "': ";
      if (const std::size_t at = reason.find(named); at != std::string::npos) {
        reason = reason.substr(at + named.size());
      } else if (const std::size_t path_at = reason.find(draft->object.mesh_path);
                 path_at != std::string::npos) {
        reason.replace(path_at, draft->object.mesh_path.size(), draft->written_path);
      }
      check_.Report(draft->path_pointer,
                    "cannot load the mesh " + Quote(draft->written_path) + ": " + reason);
      draft->valid = false;
    }
  }

  // The joint `name` of `model` that a value can be given to, or null with the problem reported.
  const Joint* SettableJoint(const Model& model, const std::string& owner, const std::string& name,
                             const std::string& pointer) {
    const std::optional<int> index = model.FindJoint(name);
    if (!index) {
      check_.Report(pointer, owner + " has no joint " + Quote(name) +
                                 " (joints: " + JoinNames(SettableJointNames(model)) + ")");
      return nullptr;
    }
    const Joint& joint = model.joint(*index);
    if (joint.type == JointType::kFixed) {
      check_.Report(pointer, "joint " + Quote(name) + " of " + owner +
                                 " is fixed and has no value (joints: " +
                                 JoinNames(SettableJointNames(model)) + ")");
      return nullptr;
    }
    if (joint.mimic) {
      const std::string& source = model.joint(joint.mimic->source_joint).name;
      check_.Report(pointer, "joint " + Quote(name) + " of " + owner + " follows joint " +
                                 Quote(source) + " (a mimic joint); set " + Quote(source) +
                                 " instead");
      return nullptr;
    }
    return &joint;
  }

  void CheckLimits(const Joint& joint, double value, const std::string& pointer) {
    if (value >= joint.limits.lower && value <= joint.limits.upper) return;
    check_.Report(pointer, FormatNumber(value) + " is outside the limits of joint " +
                               Quote(joint.name) + " [" + FormatNumber(joint.limits.lower) + ", " +
                               FormatNumber(joint.limits.upper) + "] " + JointUnit(joint));
  }

  void CheckRobotModel() {
    const Model* model = task_.robot.model.get();
    if (model == nullptr) return;
    planner::RobotSpec& robot = task_.robot;
    // The document's overrides win over the model's <uamp .../> declaration.
    if (end_effector_override_) {
      if (model->FindLink(*end_effector_override_)) {
        robot.end_effector = *end_effector_override_;
      } else {
        check_.Report("/robot/end_effector", "the robot has no link " +
                                                 Quote(*end_effector_override_) +
                                                 " (links: " + JoinNames(LinkNames(*model)) + ")");
      }
    } else if (!robot_declaration_.end_effector.empty()) {
      robot.end_effector = robot_declaration_.end_effector;
    } else {
      check_.Report(
          "/robot/end_effector",
          "missing: the robot model declares no end-effector link (no <uamp end_effector=.../>), "
          "so name one (links: " +
              JoinNames(LinkNames(*model)) + ")");
    }
    if (gripper_joint_override_) {
      if (SettableJoint(*model, "the robot", *gripper_joint_override_, "/robot/gripper_joint")) {
        robot.gripper_joint = *gripper_joint_override_;
      }
    } else {
      robot.gripper_joint = robot_declaration_.gripper_joint;
    }
    robot.arm_joints = robot_declaration_.arm_joints;
    for (const auto& [name, value] : start_joints_) {
      const std::string pointer = PointerAppend("/start/joints", name);
      if (const Joint* joint = SettableJoint(*model, "the robot", name, pointer)) {
        CheckLimits(*joint, value, pointer);
      }
    }
  }

  void CheckObjectModels() {
    for (DraftObject& draft : objects_) {
      const Model* model = draft.object.model.get();
      if (model == nullptr) continue;
      const std::string owner = "object " + Quote(draft.object.name);
      for (const auto& [name, value] : draft.joints) {
        const std::string pointer = PointerAppend(draft.pointer + "/joints", name);
        if (const Joint* joint = SettableJoint(*model, owner, name, pointer)) {
          CheckLimits(*joint, value, pointer);
        } else {
          draft.valid = false;
        }
      }
    }
  }

  // --- Step sequence
  // --------------------------------------------------------------------------------

  std::vector<std::string> ObjectNames(bool movable_only) const {
    std::vector<std::string> names;
    for (const DraftObject& draft : objects_) {
      if (draft.name && (!movable_only || draft.object.movable) &&
          std::find(names.begin(), names.end(), *draft.name) == names.end()) {
        names.push_back(*draft.name);
      }
    }
    return names;
  }

  // The object named `name`, or null with "no object named ..." reported at `pointer`. `known` is
  // set when the name belongs to an object (even a structurally broken one, which then yields null
  // too).
  const DraftObject* FindObject(const std::string& name, const std::string& pointer, bool* known) {
    for (const DraftObject& draft : objects_) {
      if (draft.name == name) {
        *known = true;
        return draft.valid ? &draft : nullptr;
      }
    }
    *known = false;
    if (!scene_readable_) return nullptr;  // No list to check names against.
    check_.Report(pointer, "no object named " + Quote(name) +
                               " in the scene (objects: " + JoinNames(ObjectNames(false)) + ")");
    return nullptr;
  }

  // The link of `object` named `link` exists? Reports at `pointer` when not.
  bool CheckLink(const DraftObject& object, const std::string& link, const std::string& pointer) {
    if (object.object.kind != ObjectKind::kUrdf) {
      if (link == object.object.name) return true;
      check_.Report(pointer, "object " + Quote(object.object.name) + " is a " +
                                 planner::ObjectKindName(object.object.kind) +
                                 " with one link, named " + Quote(object.object.name) +
                                 "; leave the link out");
      return false;
    }
    const Model* model = object.object.model.get();
    if (model == nullptr || model->FindLink(link)) return true;
    check_.Report(pointer, "object " + Quote(object.object.name) + " has no link " + Quote(link) +
                               " (links: " + JoinNames(LinkNames(*model)) + ")");
    return false;
  }

  std::string RootLinkName(const DraftObject& object) const {
    if (object.object.kind != ObjectKind::kUrdf) return object.object.name;
    const Model* model = object.object.model.get();
    return model == nullptr ? std::string() : model->link(model->root_link()).name;
  }

  // Is `name` held at this point? Reports at `pointer` when it is certainly not.
  bool CheckHeld(const std::string& name, const std::string& action, const std::string& pointer) {
    switch (held_.state) {
      case Held::State::kUnknown:
        return false;
      case Held::State::kNothing:
        check_.Report(pointer, Quote(name) + " is not held (nothing is held at this step); " +
                                   action + " needs a \"pick\" of " + Quote(name) + " before it");
        return false;
      case Held::State::kObject:
        if (held_.object == name) return true;
        check_.Report(pointer, Quote(name) + " is not held (" + Quote(held_.object) +
                                   " is, since " + held_.since + "); " + action +
                                   " needs a \"pick\" of " + Quote(name) + " before it");
        return false;
    }
    return false;
  }

  void CheckSteps() {
    for (DraftStep& draft : steps_) {
      if (draft.action.empty()) {
        held_.state = Held::State::kUnknown;
        continue;
      }
      if (!draft.step) {
        // The step is broken but its action is known: follow its effect on what is held.
        if (draft.action == "pick") held_.state = Held::State::kUnknown;
        if (draft.action == "release") held_.state = Held::State::kNothing;
        if (draft.action == "place" && draft.release != false) {
          held_.state = draft.release == true ? Held::State::kNothing : Held::State::kUnknown;
        }
        continue;
      }
      std::visit([&](auto& step) { CheckStep(step, draft.pointer); }, *draft.step);
    }
  }

  void CheckStep(planner::GotoStep& /*step*/, const std::string& /*pointer*/) {}

  void CheckStep(planner::PickStep& step, const std::string& pointer) {
    if (held_.state == Held::State::kObject) {
      check_.Report(pointer, "cannot pick " + Quote(step.object) + " while holding " +
                                 Quote(held_.object) + " (picked at " + held_.since +
                                 "); add a \"release\" step before it");
    }
    bool known = false;
    const DraftObject* object = FindObject(step.object, pointer + "/object", &known);
    bool ok = object != nullptr;
    if (object != nullptr) {
      const bool link_given = !step.link.empty();
      if (!link_given) {
        step.link = RootLinkName(*object);
      } else {
        ok = CheckLink(*object, step.link, pointer + "/link");
      }
      if (ok && !object->object.movable)
        ok = CheckFixedGrasp(*object, step.link, pointer, link_given);
    }
    // After an error that is only about the order of steps, assume the pick happened as written.
    if (ok) {
      held_ = {Held::State::kObject, step.object, step.link, pointer};
    } else {
      held_.state = Held::State::kUnknown;
    }
  }

  // A fixed object cannot be carried, only operated: it can be grasped at a link that one of its
  // joints moves (a door handle), not at its base.
  bool CheckFixedGrasp(const DraftObject& object, const std::string& link,
                       const std::string& pointer, bool link_given) {
    const Model* model = object.object.model.get();
    std::vector<std::string> moved;
    if (model != nullptr) {
      for (int l = 0; l < model->num_links(); ++l) {
        for (const int j : model->supporting_joints(l)) {
          if (IsSettable(model->joint(j))) {
            moved.push_back(model->link(l).name);
            break;
          }
        }
      }
    }
    if (object.object.kind == ObjectKind::kUrdf && model == nullptr) return true;
    if (std::find(moved.begin(), moved.end(), link) != moved.end()) return true;
    if (moved.empty()) {
      const bool primitive = object.object.kind != ObjectKind::kUrdf;
      check_.Report(pointer + "/object", Quote(object.object.name) +
                                             " is fixed and cannot be picked (movable objects: " +
                                             JoinNames(ObjectNames(true)) + "; " +
                                             (primitive ? "a primitive needs \"movable\": true)"
                                                        : "remove \"fixed\": true to carry it)"));
    } else {
      check_.Report(pointer + (link_given ? "/link" : "/object"),
                    Quote(object.object.name) +
                        " is fixed, so only a link that one of its joints moves can " +
                        "be picked (" + JoinNames(moved) + ")");
    }
    return false;
  }

  void CheckStep(planner::PlaceStep& step, const std::string& pointer) {
    bool known = false;
    const DraftObject* object = FindObject(step.object, pointer + "/object", &known);
    if (known && CheckHeld(step.object, "\"place\"", pointer + "/object") && object != nullptr &&
        !object->object.movable) {
      check_.Report(pointer + "/object", Quote(step.object) +
                                             " is fixed and cannot be placed (only movable " +
                                             "objects can; remove \"fixed\": true to carry it)");
    }
    if (step.into_object) {
      const std::string into_pointer = pointer + "/into";
      bool into_known = false;
      if (*step.into_object == step.object) {
        check_.Report(into_pointer, "an object cannot be placed into itself");
      } else if (const DraftObject* parent =
                     FindObject(*step.into_object, into_pointer, &into_known)) {
        if (!step.into_link) {
          step.into_link = RootLinkName(*parent);
        } else {
          CheckLink(*parent, *step.into_link, into_pointer);
        }
      }
    }
    if (step.release) {
      if (held_.state == Held::State::kObject || held_.state == Held::State::kNothing) {
        held_.state = Held::State::kNothing;
      }
    }
  }

  void CheckStep(planner::MoveJointStep& step, const std::string& pointer) {
    bool known = false;
    const DraftObject* object = FindObject(step.object, pointer + "/object", &known);
    const bool held = known && CheckHeld(step.object, "\"move_joint\"", pointer + "/object");
    if (object == nullptr) return;
    if (object->object.kind != ObjectKind::kUrdf) {
      check_.Report(pointer + "/object",
                    Quote(step.object) + " is a " + planner::ObjectKindName(object->object.kind) +
                        " and has no joints; move_joint needs an articulated URDF object");
      return;
    }
    const Model* model = object->object.model.get();
    if (model == nullptr) return;
    const Joint* joint =
        SettableJoint(*model, "object " + Quote(step.object), step.joint, pointer + "/joint");
    if (joint == nullptr) return;
    CheckLimits(*joint, step.to, pointer + "/to");
    if (!held) return;
    // The joint must be between the object's root and the grasped link, or the grasp cannot move
    // it.
    const std::optional<int> link = model->FindLink(held_.link);
    if (!link) return;
    const std::vector<int>& supporting = model->supporting_joints(*link);
    const int joint_index = *model->FindJoint(step.joint);
    if (std::find(supporting.begin(), supporting.end(), joint_index) == supporting.end()) {
      std::vector<std::string> names;
      for (const int j : supporting) {
        if (IsSettable(model->joint(j))) names.push_back(model->joint(j).name);
      }
      check_.Report(pointer + "/joint", "joint " + Quote(step.joint) +
                                            " does not move the grasped link " + Quote(held_.link) +
                                            " (joints that do: " + JoinNames(names) +
                                            "); pick a link that the joint moves");
    }
  }

  void CheckStep(planner::ReleaseStep& /*step*/, const std::string& pointer) {
    if (held_.state == Held::State::kNothing) {
      check_.Report(pointer, "nothing is held at this step, so there is nothing to release");
    }
    held_.state = Held::State::kNothing;
  }

  // --- Result
  // ---------------------------------------------------------------------------------------

  Task Assemble() {
    Task task = std::move(task_);
    for (const auto& [name, value] : start_joints_) task.start.joints[name] = value;
    for (DraftObject& draft : objects_) {
      for (const auto& [name, value] : draft.joints) draft.object.joints[name] = value;
      for (DraftContainer& c : draft.containers)
        draft.object.containers.push_back(std::move(c.spec));
      task.scene.push_back(std::move(draft.object));
    }
    for (DraftStep& draft : steps_) task.steps.push_back(std::move(*draft.step));
    for (DraftGoal& draft : goals_) task.goals.push_back(std::move(*draft.fact));
    for (auto& [pointer, hint] : places_) task.places.push_back(std::move(hint));
    return task;
  }

  const TaskContext& context_;
  std::vector<Problem>* problems_;
  std::vector<Problem>* warnings_;
  Checker check_;
  ModelLoader load_model_;

  Task task_;
  bool robot_valid_ = false;
  bool robot_path_ok_ = false;
  std::string robot_pointer_;
  std::string robot_written_;
  std::optional<std::string> end_effector_override_;
  std::optional<std::string> gripper_joint_override_;
  planner::RobotDeclaration robot_declaration_;
  JointValues start_joints_;
  bool start_joints_valid_ = false;
  std::vector<DraftObject> objects_;
  bool scene_readable_ = true;
  std::vector<DraftStep> steps_;
  // Faults whose structure is valid, with their pointers: checked against the scene by CheckFaults.
  std::vector<std::pair<planner::Fault, std::string>> faults_;
  std::vector<DraftGoal> goals_;
  std::vector<std::pair<std::string, planner::PlaceHint>> places_;  // pointer, hint
  Held held_;
};

}  // namespace

TaskContext TaskFileContext(const std::string& task_file) {
  TaskContext context;
  context.path_policy = PathPolicy::kRelativeToTaskFile;
  context.base_dir = std::filesystem::absolute(task_file).parent_path().string();
  return context;
}

TaskContext ModelRootContext(const std::string& model_root) {
  TaskContext context;
  context.path_policy = PathPolicy::kInsideModelRoot;
  context.base_dir = model_root;
  return context;
}

TaskParseResult ParseTask(const JsonValue& document, const TaskContext& context) {
  TaskParseResult result;
  for (const detail::RepeatedKey& k : document.impl().repeated()) {
    result.problems.push_back({k.pointer, detail::RepeatedKeyMessage(k.key)});
  }
  const std::shared_ptr<const Json> value = document.impl().Ordered();
  if (const std::optional<std::string> deep = detail::TooDeepPointer(*value, kMaxTaskDepth)) {
    result.problems.push_back({*deep, TaskTooDeepMessage()});
    return result;
  }
  TaskParser parser(context, &result.problems, &result.warnings);
  std::optional<Task> task = parser.Parse(*value);
  if (result.problems.empty() && task) {
    for (const Problem& warning : result.warnings) task->warnings.push_back(FormatProblem(warning));
    result.task = std::move(task);
  }
  return result;
}

TaskParseResult ParseTask(std::string_view json_text, const TaskContext& context) {
  detail::Parsed<Json> parsed = detail::ParseJson<Json>(
      json_text, {.max_depth = kMaxTaskDepth, .collect_repeated_keys = true});
  if (parsed.too_deep) return {std::nullopt, {{parsed.too_deep_pointer, TaskTooDeepMessage()}}};
  if (!parsed.value) {
    const JsonSyntaxError& error = *parsed.syntax_error;
    TaskParseResult result;
    result.problems.push_back(
        {error.pointer, "the document is not valid JSON: " + FormatJsonSyntaxError(error)});
    result.syntax_error = error;
    return result;
  }
  return ParseTask(
      JsonValue(std::make_shared<const JsonValue::Impl>(
          std::make_shared<const Json>(std::move(*parsed.value)), std::move(parsed.repeated))),
      context);
}

TaskParseResult ParseTaskFile(const std::string& path, const ModelLoader& load_model) {
  std::ifstream file(path, std::ios::binary);
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) {
    return {std::nullopt, {{"", "cannot read the task file: it is a folder"}}};
  }
  if (!file) {
    return {std::nullopt,
            {{"", std::string("cannot read the task file") + (std::filesystem::exists(path, error)
                                                                  ? ": permission denied"
                                                                  : ": no such file")}}};
  }
  std::ostringstream text;
  text << file.rdbuf();
  TaskContext context = TaskFileContext(path);
  if (load_model) context.load_model = load_model;
  return ParseTask(text.str(), context);
}

}  // namespace uamp::proto
