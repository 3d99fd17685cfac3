#include "task_rules.h"

namespace uamp::test {
namespace {

using Edit = std::function<void(Json*)>;

Edit Set(const std::string& pointer, Json value) {
  return [pointer, value](Json* document) { (*document)[Json::json_pointer(pointer)] = value; };
}

Edit Erase(const std::string& pointer) {
  return [pointer](Json* document) {
    const Json::json_pointer p(pointer);
    Json& parent = document->at(p.parent_pointer());
    if (parent.is_array()) {
      parent.erase(static_cast<std::size_t>(std::stoul(p.back())));
    } else {
      parent.erase(p.back());
    }
  };
}

Edit All(std::vector<Edit> edits) {
  return [edits](Json* document) {
    for (const Edit& edit : edits) edit(document);
  };
}

const char* const kTopKeys =
    "(valid keys: format, name, robot, start, scene, steps, goals, places, planner, simulation, extensions)";
const char* const kPoseWhat =
    R"(a pose object ({"xyz": [x, y, z], "rpy": [roll, pitch, yaw]} or "quat": [x, y, z, w]))";
const char* const kSamplers =
    "(samplers: RRTConnect, RRT, RRTstar, BITstar, PRM, LazyPRM, KPIECE1, BKPIECE1, EST)";
const char* const kObjects = "(objects: floor, cabinet, toy, pillar)";
const char* const kCabinetLinks = "(links: cabinet, shelf, door, door_handle, door_handle_grasp)";
const char* const kRobotJoints =
    "(joints: gen1_tilt, gen1_twist, gen2_tilt, gen2_twist, gen3_tilt, gen3_twist, gen4_tilt, gen4_twist, "
    "arm_1, arm_2, arm_3, gripper)";
const char* const kRobotLinks =
    "(links: base_link, gen1_gimbal, gen1_rotor, gen2_gimbal, gen2_rotor, gen3_gimbal, gen3_rotor, "
    "gen4_gimbal, gen4_rotor, arm_link_1, arm_link_2, arm_link_3, gripper_body, gripper_finger_left, "
    "gripper_finger_right, ee_link)";

std::vector<RuleCase> MakeCases() {
  std::vector<RuleCase> c;
  // --- The document.
  c.push_back({"format_missing", Erase("/format"),
               {R"(/format: missing required key "format" (the first key of a task is "format": "uamp.task/1"))"}});
  c.push_back({"format_unsupported", Set("/format", "uamp.task/2"),
               {R"(/format: unsupported format "uamp.task/2" (this version of uamp reads "uamp.task/1"))"}});
  c.push_back({"format_not_string", Set("/format", 1),
               {R"(/format: expected the string "uamp.task/1", got 1)"}});
  c.push_back({"unknown_top_level_key", Set("/planer", Json::object()),
               {std::string(R"(/planer: unknown key "planer" )") + kTopKeys}});
  c.push_back({"extensions_not_object", Set("/extensions", 3),
               {"/extensions: expected an object (its content is free), got 3"}});
  c.push_back({"name_empty", Set("/name", ""), {"/name: must not be empty"}});
  c.push_back({"name_not_string", Set("/name", 3), {"/name: expected a string, got 3"}});

  // --- Robot.
  c.push_back({"robot_unknown", Set("/robot", "uav"),
               {R"(/robot: unknown robot "uav" (built-in robots: uam; for your own model write {"urdf": "path/to/robot.urdf"}))"}});
  c.push_back({"robot_wrong_type", Set("/robot", 3),
               {R"(/robot: expected a built-in robot name (e.g. "uam") or {"urdf": "path/to/robot.urdf"}, got 3)"}});
  c.push_back({"robot_urdf_missing", Set("/robot", Json{{"end_effector", "ee_link"}}),
               {R"(/robot/urdf: missing required key "urdf" (the robot's URDF file))"}});
  c.push_back({"robot_unknown_key",
               Set("/robot", Json{{"urdf", "package://uamp/models/uam.urdf"}, {"end_efector", "ee_link"}}),
               {R"(/robot/end_efector: unknown key "end_efector" (valid keys: urdf, end_effector, gripper_joint, base))"}});
  c.push_back({"robot_base_unknown",
               Set("/robot", Json{{"urdf", "package://uamp/models/uam.urdf"}, {"base", "fixed"}}),
               {R"(/robot/base: unknown base "fixed" (bases: floating))"}});
  c.push_back({"robot_file_missing", Set("/robot", Json{{"urdf", "robots/mine.urdf"}}),
               {R"(/robot/urdf: file "robots/mine.urdf" does not exist (looked for {dir}/robots/mine.urdf))"}});

  // --- Poses (through start.base) and the start state.
  c.push_back({"start_unknown_key", Set("/start/velocity", 0),
               {R"(/start/velocity: unknown key "velocity" (valid keys: base, joints))"}});
  c.push_back({"pose_not_object", Set("/start/base", Json::array({0, 0, 1})),
               {std::string("/start/base: expected ") + kPoseWhat + ", got an array"}});
  c.push_back({"pose_unknown_key", Set("/start/base/ypr", Json::array({0, 0, 0})),
               {R"(/start/base/ypr: unknown key "ypr" (valid keys: xyz, rpy, quat))"}});
  c.push_back({"pose_xyz_length", Set("/start/base/xyz", Json::array({0, 1})),
               {"/start/base/xyz: expected an array of 3 numbers, got an array of 2 elements"}});
  c.push_back({"pose_xyz_element", Set("/start/base/xyz/1", "one"),
               {R"(/start/base/xyz/1: expected a number, got "one")"}});
  c.push_back({"pose_rpy_and_quat", Set("/start/base/quat", Json::array({0, 0, 0, 1})),
               {R"(/start/base: give the orientation either as "rpy" or as "quat", not both)"}});
  c.push_back({"pose_quat_zero",
               All({Erase("/start/base/rpy"), Set("/start/base/quat", Json::array({0, 0, 0, 0}))}),
               {"/start/base/quat: the quaternion is zero; give a unit quaternion [x, y, z, w] (the identity is "
                "[0, 0, 0, 1])"}});
  c.push_back({"pose_quat_length",
               All({Erase("/start/base/rpy"), Set("/start/base/quat", Json::array({0, 0, 1}))}),
               {"/start/base/quat: expected an array of 4 numbers [x, y, z, w], got an array of 3 elements"}});
  c.push_back({"start_joints_not_object", Set("/start/joints", Json::array({0.0})),
               {R"(/start/joints: expected an object of joint values ({"joint_name": value, ...}), got an array)"}});
  c.push_back({"start_joint_not_number", Set("/start/joints/arm_1", "zero"),
               {R"(/start/joints/arm_1: expected a number, got "zero")"}});

  // --- Scene.
  c.push_back({"scene_not_array", Set("/scene", Json::object()),
               {"/scene: expected an array of objects, got an object"}});
  c.push_back({"object_not_object", Set("/scene/3", "pillar"),
               {R"(/scene/3: expected an object (a scene object), got "pillar")"}});
  c.push_back({"object_name_missing", Erase("/scene/0/name"),
               {R"(/scene/0/name: missing required key "name" (every scene object needs a unique name))"}});
  c.push_back({"object_name_empty", Set("/scene/0/name", ""), {"/scene/0/name: must not be empty"}});
  c.push_back({"object_name_slash", Set("/scene/0/name", "floor/tiles"),
               {R"(/scene/0/name: object names must not contain '/' (it separates object and link in "into"), got "floor/tiles")"}});
  c.push_back({"object_name_duplicate", Set("/scene/3/name", "toy"),
               {R"(/scene/3/name: duplicate object name "toy" (also /scene/2/name); names must be unique)"}});
  c.push_back({"object_no_shape", Erase("/scene/3/cylinder"),
               {R"(/scene/3: an object needs one of "urdf", "box", "cylinder", "sphere" or "mesh")"}});
  c.push_back({"object_two_shapes", Set("/scene/3/box", Json{{"size", {1, 1, 1}}}),
               {R"(/scene/3: an object has exactly one shape, but this one has "box", "cylinder"; keep one)"}});
  c.push_back({"object_key_of_other_kind", Set("/scene/3/joints", Json::object()),
               {R"(/scene/3/joints: unknown key "joints" for a cylinder object (valid keys: name, cylinder, pose, movable, fixed, containers))"}});
  c.push_back({"box_size_missing", Set("/scene/0/box", Json::object()),
               {R"(/scene/0/box/size: missing required key "size" (full extents [x, y, z] in metres))"}});
  c.push_back({"box_size_not_positive", Set("/scene/0/box/size/2", 0),
               {"/scene/0/box/size/2: must be positive, got 0"}});
  c.push_back({"box_size_length", Set("/scene/0/box/size", Json::array({8, 8})),
               {"/scene/0/box/size: expected an array of 3 numbers, got an array of 2 elements"}});
  c.push_back({"box_unknown_key", Set("/scene/0/box/radius", 1),
               {R"(/scene/0/box/radius: unknown key "radius" (valid keys: size))"}});
  c.push_back({"cylinder_radius_missing", Erase("/scene/3/cylinder/radius"),
               {R"(/scene/3/cylinder/radius: missing required key "radius" (metres))"}});
  c.push_back({"cylinder_length_not_positive", Set("/scene/3/cylinder/length", -2.0),
               {"/scene/3/cylinder/length: must be positive, got -2"}});
  c.push_back({"sphere_radius_not_positive",
               All({Erase("/scene/3/cylinder"), Set("/scene/3/sphere", Json{{"radius", 0}})}),
               {"/scene/3/sphere/radius: must be positive, got 0"}});
  c.push_back({"mesh_file_missing_key",
               All({Erase("/scene/3/cylinder"), Set("/scene/3/mesh", Json{{"scale", {1, 1, 1}}})}),
               {R"(/scene/3/mesh/file: missing required key "file" (an STL, OBJ or DAE file))"}});
  c.push_back({"mesh_scale_not_positive",
               All({Erase("/scene/3/cylinder"),
                    Set("/scene/3/mesh", Json{{"file", "package://uamp/README.md"}, {"scale", {1, -1, 1}}})}),
               {"/scene/3/mesh/scale/1: must be positive, got -1"}});
  c.push_back({"mesh_file_does_not_exist",
               All({Erase("/scene/3/cylinder"), Set("/scene/3/mesh", Json{{"file", "meshes/pillar.stl"}})}),
               {R"(/scene/3/mesh/file: file "meshes/pillar.stl" does not exist (looked for {dir}/meshes/pillar.stl))"}});
  c.push_back({"mesh_cannot_be_loaded",
               All({Erase("/scene/3/cylinder"),
                    Set("/scene/3/mesh", Json{{"file", "package://uamp/tests/proto/data/broken.urdf"}})}),
               {R"(/scene/3/mesh/file: cannot load the mesh "package://uamp/tests/proto/data/broken.urdf": Validation failed: aiScene::mNumMeshes is 0. At least one mesh must be there)"}});
  c.push_back({"movable_not_bool", Set("/scene/3/movable", "yes"),
               {R"(/scene/3/movable: expected true or false, got "yes")"}});
  c.push_back({"movable_contradicts_fixed",
               All({Set("/scene/3/movable", true), Set("/scene/3/fixed", true)}),
               {R"(/scene/3/fixed: "movable": true contradicts "fixed": true; keep one of them)"}});
  c.push_back({"urdf_not_string", Set("/scene/2/urdf", Json::array()),
               {"/scene/2/urdf: expected a string, got an array"}});

  // --- Paths.
  c.push_back({"urdf_file_does_not_exist", Set("/scene/2/urdf", "models/toy.urdf"),
               {R"(/scene/2/urdf: file "models/toy.urdf" does not exist (looked for {dir}/models/toy.urdf))"}});
  c.push_back({"package_file_does_not_exist", Set("/scene/2/urdf", "package://uamp/models/objects/toyy.urdf"),
               {R"(/scene/2/urdf: file "package://uamp/models/objects/toyy.urdf" does not exist (looked for {data}/models/objects/toyy.urdf))"}});
  c.push_back({"package_unknown", Set("/scene/2/urdf", "package://toys/toy.urdf"),
               {R"(/scene/2/urdf: unknown package "toys" (the only package is "uamp": package://uamp/<path> names a bundled model))"}});
  c.push_back({"package_escapes_data", Set("/scene/2/urdf", "package://uamp/../../etc/passwd"),
               {R"(/scene/2/urdf: "package://uamp/../../etc/passwd" leaves the bundled data folder {data})"}});
  c.push_back({"package_without_path", Set("/scene/2/urdf", "package://uamp/"),
               {R"(/scene/2/urdf: "package://uamp/" names no file (write package://uamp/<path>, e.g. package://uamp/models/objects/cabinet.urdf))"}});
  c.push_back({"uri_scheme_unsupported", Set("/scene/2/urdf", "https://example.com/toy.urdf"),
               {R"(/scene/2/urdf: unsupported URI scheme "https" (use package://uamp/<path> or a file path))"}});
  c.push_back({"file_uri_relative", Set("/scene/2/urdf", "file://models/toy.urdf"),
               {R"(/scene/2/urdf: a file:// URI needs an absolute path (file:///abs/path), got "file://models/toy.urdf")"}});
  c.push_back({"path_is_folder", Set("/scene/2/urdf", "package://uamp/models"),
               {R"(/scene/2/urdf: "package://uamp/models" is a folder, not a file (looked for {data}/models))"}});

  // --- Steps: structure.
  c.push_back({"steps_not_array", Set("/steps", Json::object()),
               {"/steps: expected an array of steps, got an object"}});
  c.push_back({"step_not_object", Set("/steps/7", "release"),
               {R"(/steps/7: expected a step object ({"action": ...}), got "release")"}});
  c.push_back({"step_action_missing", Set("/steps/7", Json{{"retreat", 0.1}}),
               {R"(/steps/7/action: missing required key "action" (one of goto, pick, place, move_joint, release))"}});
  c.push_back({"step_action_unknown", Set("/steps/7/action", "let_go"),
               {R"(/steps/7/action: unknown action "let_go" (actions: goto, pick, place, move_joint, release))"}});
  c.push_back({"step_action_not_string", Set("/steps/7/action", 5),
               {"/steps/7/action: expected action name (a string), got 5"}});
  c.push_back({"step_unknown_key", Set("/steps/3/pose", Json::object()),
               {R"(/steps/3/pose: unknown key "pose" for action "pick" (valid keys: action, object, link, grasp))"}});
  c.push_back({"goto_without_target", Set("/steps/8", Json{{"action", "goto"}}),
               {R"(/steps/8: "goto" needs a "base" pose, an "ee" pose, or both)"}});
  c.push_back({"goto_pose_invalid", Set("/steps/8", Json{{"action", "goto"}, {"ee", {{"xyz", {1, 2}}}}}),
               {"/steps/8/ee/xyz: expected an array of 3 numbers, got an array of 2 elements"}});
  c.push_back({"tolerance_not_object", Set("/steps/4/tolerance", 0.01),
               {R"(/steps/4/tolerance: expected a pose tolerance ({"position": metres, "orientation": radians}), got 0.01)"}});
  c.push_back({"tolerance_unknown_key", Set("/steps/4/tolerance", Json{{"angle", 0.1}}),
               {R"(/steps/4/tolerance/angle: unknown key "angle" (valid keys: position, orientation))"}});
  c.push_back({"tolerance_not_positive", Set("/steps/4/tolerance", Json{{"orientation", 0}}),
               {"/steps/4/tolerance/orientation: must be positive, got 0"}});
  c.push_back({"pick_object_missing", Erase("/steps/3/object"),
               {R"(/steps/3/object: missing required key "object" (the name of a scene object))"}});
  c.push_back({"pick_object_not_string", Set("/steps/3/object", 2),
               {"/steps/3/object: expected a string, got 2"}});
  c.push_back({"pick_link_empty", Set("/steps/0/link", ""), {"/steps/0/link: must not be empty"}});
  c.push_back({"pick_grasp_invalid", Set("/steps/3/grasp", Json{{"quat", {0, 0, 0, 0}}}),
               {"/steps/3/grasp/quat: the quaternion is zero; give a unit quaternion [x, y, z, w] (the identity "
                "is [0, 0, 0, 1])"}});
  c.push_back({"place_pose_missing", Erase("/steps/4/pose"),
               {R"(/steps/4/pose: missing required key "pose" (the target pose of the object))"}});
  c.push_back({"place_release_not_bool", Set("/steps/4/release", "yes"),
               {R"(/steps/4/release: expected true or false, got "yes")"}});
  c.push_back({"place_straight_not_bool", Set("/steps/4/straight", 1),
               {"/steps/4/straight: expected true or false, got 1"}});
  c.push_back({"place_into_malformed", Set("/steps/4/into", "cabinet/"),
               {R"(/steps/4/into: expected "object/link" (or just "object" for its root link), got "cabinet/")"}});
  c.push_back({"place_into_without_release",
               All({Set("/steps/8", Json{{"action", "pick"}, {"object", "toy"}}),
                    Set("/steps/9", Json{{"action", "place"}, {"object", "toy"}, {"pose", Json::object()},
                                         {"into", "cabinet"}, {"release", false}})}),
               {R"(/steps/9/into: "into" is the parent after the release, so it needs "release": true)"}});
  c.push_back({"move_joint_joint_missing", Erase("/steps/1/joint"),
               {R"(/steps/1/joint: missing required key "joint" (a joint of the object))"}});
  c.push_back({"move_joint_to_missing", Erase("/steps/1/to"),
               {R"(/steps/1/to: missing required key "to" (the joint's target value, rad or m))"}});
  c.push_back({"move_joint_to_not_number", Set("/steps/1/to", "open"),
               {R"(/steps/1/to: expected a number, got "open")"}});
  c.push_back({"move_joint_tolerance_not_positive", Set("/steps/1/tolerance", -0.1),
               {"/steps/1/tolerance: must be positive, got -0.1"}});
  c.push_back({"release_retreat_negative", Set("/steps/2/retreat", -0.05),
               {"/steps/2/retreat: must be zero or positive, got -0.05"}});
  c.push_back({"release_unknown_key", Set("/steps/2/object", "cabinet"),
               {R"(/steps/2/object: unknown key "object" for action "release" (valid keys: action, retreat))"}});

  // --- Planner options.
  c.push_back({"planner_not_object", Set("/planner", "RRTConnect"),
               {R"(/planner: expected an object, got "RRTConnect")"}});
  c.push_back({"planner_unknown_key", Set("/planner/planner", "RRT"),
               {R"(/planner/planner: unknown key "planner" (valid keys: seed, sampler, sampling_time_s, optimizer, waypoints, time_limit_s, safety_distance, velocity_weight, acceleration_weight, mode, symbolic_search, goal_attempts, workspace))"}});
  c.push_back({"seed_not_integer", Set("/planner/seed", 1.5), {"/planner/seed: expected an integer, got 1.5"}});
  c.push_back({"seed_not_number", Set("/planner/seed", "1"), {R"(/planner/seed: expected an integer, got "1")"}});
  c.push_back({"seed_negative", Set("/planner/seed", -1),
               {"/planner/seed: must be an integer between 0 and 4294967295, got -1"}});
  c.push_back({"seed_too_large", Set("/planner/seed", 4294967296LL),
               {"/planner/seed: must be an integer between 0 and 4294967295, got 4294967296"}});
  c.push_back({"sampler_unknown", Set("/planner/sampler", "RRT*"),
               {std::string(R"(/planner/sampler: unknown sampler "RRT*" )") + kSamplers}});
  c.push_back({"sampler_not_string", Set("/planner/sampler", 1),
               {"/planner/sampler: expected sampler name (a string), got 1"}});
  c.push_back({"optimizer_unknown", Set("/planner/optimizer", "ipopt"),
               {R"(/planner/optimizer: unknown optimizer "ipopt" (optimizers: AUGLAG, SLSQP, CCSAQ, none))"}});
  c.push_back({"waypoints_too_few", Set("/planner/waypoints", 1),
               {"/planner/waypoints: must be an integer between 2 and 1000, got 1"}});
  c.push_back({"waypoints_too_many", Set("/planner/waypoints", 5000),
               {"/planner/waypoints: must be an integer between 2 and 1000, got 5000"}});
  c.push_back({"sampling_time_not_positive", Set("/planner/sampling_time_s", 0),
               {"/planner/sampling_time_s: must be positive, got 0"}});
  c.push_back({"time_limit_not_positive", Set("/planner/time_limit_s", -5),
               {"/planner/time_limit_s: must be positive, got -5"}});
  c.push_back({"sampling_time_too_long", Set("/planner/sampling_time_s", 1e300),
               {"/planner/sampling_time_s: must be at most 3600 s, got 1e+300"}});
  c.push_back({"time_limit_too_long", Set("/planner/time_limit_s", 1e6),
               {"/planner/time_limit_s: must be at most 86400 s, got 1e+06"}});
  c.push_back({"safety_distance_too_large", Set("/planner/safety_distance", 2),
               {"/planner/safety_distance: must be at most 1 m, got 2"}});
  c.push_back({"velocity_weight_too_large", Set("/planner/velocity_weight", 1e300),
               {"/planner/velocity_weight: must be at most 1e+06, got 1e+300"}});
  c.push_back({"safety_distance_negative", Set("/planner/safety_distance", -0.01),
               {"/planner/safety_distance: must be zero or positive, got -0.01"}});
  c.push_back({"velocity_weight_negative", Set("/planner/velocity_weight", -1),
               {"/planner/velocity_weight: must be zero or positive, got -1"}});
  c.push_back({"acceleration_weight_not_number", Set("/planner/acceleration_weight", Json()),
               {"/planner/acceleration_weight: expected a number, got null"}});
  c.push_back({"mode_unknown", Set("/planner/mode", "joint"),
               {R"(/planner/mode: unknown mode "joint" (modes: vkc, decoupled))"}});

  // --- Simulation options.
  c.push_back({"simulation_not_object", Set("/simulation", true),
               {"/simulation: expected an object, got true"}});
  c.push_back(
      {"simulation_unknown_key",
       Set("/simulation/gravity", -9.81),
       {R"(/simulation/gravity: unknown key "gravity" (valid keys: seed, duration_margin_s, noise, delay_s, wind, physics_step_s, allocation, downwash, wind_velocity, mismatch, degraded_generator, noise_scale, faults))"}});
  // The wind as a velocity field, the model mismatch, the degraded generator, the noise scale.
  c.push_back({"wind_velocity_not_object",
               Set("/simulation/wind_velocity", 3),
               {"/simulation/wind_velocity: expected an object, got 3"}});
  c.push_back(
      {"wind_velocity_unknown_key",
       Set("/simulation/wind_velocity/speed", 3),
       {R"(/simulation/wind_velocity/speed: unknown key "speed" (valid keys: mean_m_s, gust, turbulence))"}});
  c.push_back(
      {"wind_mean_too_fast",
       Set("/simulation/wind_velocity/mean_m_s", Json::array({1, -60, 0})),
       {"/simulation/wind_velocity/mean_m_s/1: must be between -50 m/s and 50 m/s, got -60"}});
  c.push_back({"gust_duration_zero",
               Set("/simulation/wind_velocity/gust/duration_s", 0),
               {"/simulation/wind_velocity/gust/duration_s: must be positive, got 0"}});
  c.push_back(
      {"gust_amplitude_negative",
       Set("/simulation/wind_velocity/gust/amplitude_m_s", -1),
       {"/simulation/wind_velocity/gust/amplitude_m_s: must be between 0 m/s and 50 m/s, got -1"}});
  c.push_back(
      {"gust_start_negative",
       Set("/simulation/wind_velocity/gust/start_s", -1),
       {"/simulation/wind_velocity/gust/start_s: must be between 0 s and 86400 s, got -1"}});
  c.push_back({"gust_direction_zero",
               Set("/simulation/wind_velocity/gust/direction", Json::array({0, 0, 0})),
               {"/simulation/wind_velocity/gust/direction: must not be a zero vector"}});
  c.push_back(
      {"gust_unknown_key",
       Set("/simulation/wind_velocity/gust/peak", 1),
       {R"(/simulation/wind_velocity/gust/peak: unknown key "peak" (valid keys: start_s, duration_s, amplitude_m_s, direction))"}});
  c.push_back({"turbulence_sigma_negative",
               Set("/simulation/wind_velocity/turbulence/sigma_m_s", Json::array({1, 1, -1})),
               {"/simulation/wind_velocity/turbulence/sigma_m_s/2: must be between 0 m/s and 50 "
                "m/s, got -1"}});
  c.push_back({"turbulence_length_zero",
               Set("/simulation/wind_velocity/turbulence/length_scale_m", Json::array({0, 10, 10})),
               {"/simulation/wind_velocity/turbulence/length_scale_m/0: must be positive, got 0"}});
  c.push_back({"turbulence_airspeed_zero",
               Set("/simulation/wind_velocity/turbulence/airspeed_m_s", 0),
               {"/simulation/wind_velocity/turbulence/airspeed_m_s: must be positive, got 0"}});
  c.push_back({"turbulence_seed_negative",
               Set("/simulation/wind_velocity/turbulence/seed", -1),
               {"/simulation/wind_velocity/turbulence/seed: must be an integer between 0 and "
                "4294967295, got -1"}});
  c.push_back(
      {"mismatch_unknown_key",
       Set("/simulation/mismatch/mass", 1.2),
       {R"(/simulation/mismatch/mass: unknown key "mass" (valid keys: mass_scale, inertia_scale, com_offset_m, thrust_scale, drag_torque_scale, motor_time_constant_scale, gimbal_rate_scale))"}});
  c.push_back({"mismatch_mass_scale_zero",
               Set("/simulation/mismatch/mass_scale", 0),
               {"/simulation/mismatch/mass_scale: must be between 0.1 and 10, got 0"}});
  c.push_back({"mismatch_inertia_scale_large",
               Set("/simulation/mismatch/inertia_scale", 11),
               {"/simulation/mismatch/inertia_scale: must be between 0.1 and 10, got 11"}});
  c.push_back({"mismatch_com_offset_large",
               Set("/simulation/mismatch/com_offset_m", Json::array({0, 0.2, 0})),
               {"/simulation/mismatch/com_offset_m/1: must be between -0.1 m and 0.1 m, got 0.2"}});
  c.push_back({"mismatch_thrust_scale_string",
               Set("/simulation/mismatch/thrust_scale", "1.1"),
               {R"(/simulation/mismatch/thrust_scale: expected a number, got "1.1")"}});
  c.push_back({"mismatch_drag_torque_negative",
               Set("/simulation/mismatch/drag_torque_scale", -1),
               {"/simulation/mismatch/drag_torque_scale: must be between 0 and 10, got -1"}});
  c.push_back(
      {"mismatch_motor_time_constant_small",
       Set("/simulation/mismatch/motor_time_constant_scale", 0.01),
       {"/simulation/mismatch/motor_time_constant_scale: must be between 0.1 and 10, got 0.01"}});
  c.push_back({"mismatch_gimbal_rate_zero",
               Set("/simulation/mismatch/gimbal_rate_scale", 0),
               {"/simulation/mismatch/gimbal_rate_scale: must be between 0.1 and 10, got 0"}});
  c.push_back(
      {"degraded_generator_index",
       Set("/simulation/degraded_generator", Json{{"index", 4}, {"thrust_scale", 0.5}}),
       {"/simulation/degraded_generator/index: must be an integer between 0 and 3, got 4"}});
  c.push_back({"degraded_generator_scale",
               Set("/simulation/degraded_generator", Json{{"index", 1}, {"thrust_scale", 1.5}}),
               {"/simulation/degraded_generator/thrust_scale: must be between 0 and 1, got 1.5"}});
  c.push_back(
      {"degraded_generator_missing_index",
       Set("/simulation/degraded_generator", Json{{"thrust_scale", 0.5}}),
       {R"(/simulation/degraded_generator/index: missing required key "index" (the generator, 0..3))"}});
  c.push_back({"noise_scale_negative",
               Set("/simulation/noise_scale", -1),
               {"/simulation/noise_scale: must be between 0 and 100, got -1"}});
  c.push_back({"allocation_unknown", Set("/simulation/allocation", "lsq"),
               {R"(/simulation/allocation: unknown allocation method "lsq" (methods: pseudo_inverse, nullspace, downwash_aware))"}});
  c.push_back({"downwash_not_bool", Set("/simulation/downwash", 1),
               {"/simulation/downwash: expected true or false, got 1"}});
  c.push_back({"simulation_seed_not_integer", Set("/simulation/seed", 0.5),
               {"/simulation/seed: expected an integer, got 0.5"}});
  c.push_back({"noise_not_bool", Set("/simulation/noise", "off"),
               {R"(/simulation/noise: expected true or false, got "off")"}});
  c.push_back({"delay_negative", Set("/simulation/delay_s", -0.02),
               {"/simulation/delay_s: must be zero or positive, got -0.02"}});
  c.push_back({"wind_length", Set("/simulation/wind", Json::array({1, 0})),
               {"/simulation/wind: expected an array of 3 numbers, got an array of 2 elements"}});
  c.push_back({"physics_step_too_large", Set("/simulation/physics_step_s", 0.1),
               {"/simulation/physics_step_s: must be between 1e-05 s and 0.01 s, got 0.1"}});
  c.push_back({"duration_margin_too_large", Set("/simulation/duration_margin_s", 1e6),
               {"/simulation/duration_margin_s: must be between 0 s and 600 s, got 1e+06"}});

  // --- The step sequence: what is held.
  c.push_back({"pick_unknown_object", Set("/steps/3/object", "toyy"),
               {std::string(R"(/steps/3/object: no object named "toyy" in the scene )") + kObjects}});
  c.push_back({"pick_fixed_primitive", Set("/steps/3/object", "pillar"),
               {R"(/steps/3/object: "pillar" is fixed and cannot be picked (movable objects: cabinet, toy; a primitive needs "movable": true))"}});
  c.push_back({"pick_while_holding", Erase("/steps/2"),
               {R"(/steps/2: cannot pick "toy" while holding "cabinet" (picked at /steps/0); add a "release" step before it)"}});
  c.push_back({"place_with_nothing_held", Erase("/steps/3"),
               {R"(/steps/3/object: "toy" is not held (nothing is held at this step); "place" needs a "pick" of "toy" before it)"}});
  c.push_back({"place_of_other_object",
               All({Set("/scene/3/movable", true), Set("/steps/3/object", "pillar")}),
               {R"(/steps/4/object: "toy" is not held ("pillar" is, since /steps/3); "place" needs a "pick" of "toy" before it)"}});
  c.push_back({"place_of_fixed_object",
               All({Set("/scene/1/fixed", true),
                    Set("/steps/1", Json{{"action", "place"}, {"object", "cabinet"}, {"pose", Json::object()},
                                         {"release", false}})}),
               {R"(/steps/1/object: "cabinet" is fixed and cannot be placed (only movable objects can; remove "fixed": true to carry it))"}});
  c.push_back({"move_joint_not_held", Erase("/steps/0"),
               {R"(/steps/0/object: "cabinet" is not held (nothing is held at this step); "move_joint" needs a "pick" of "cabinet" before it)",
                "/steps/1: nothing is held at this step, so there is nothing to release"}});
  c.push_back({"release_with_nothing_held", Set("/steps/8", Json{{"action", "release"}}),
               {"/steps/8: nothing is held at this step, so there is nothing to release"}});
  c.push_back({"into_unknown_object", Set("/steps/4/into", "cupboard/shelf"),
               {std::string(R"(/steps/4/into: no object named "cupboard" in the scene )") + kObjects}});
  c.push_back({"into_itself", Set("/steps/4/into", "toy"),
               {"/steps/4/into: an object cannot be placed into itself"}});
  c.push_back({"link_of_primitive",
               All({Set("/scene/3/movable", true), Set("/steps/3/object", "pillar"), Set("/steps/3/link", "top"),
                    Set("/steps/4/object", "pillar")}),
               {R"(/steps/3/link: object "pillar" is a cylinder with one link, named "pillar"; leave the link out)"}});
  c.push_back({"move_joint_of_primitive",
               All({Set("/scene/3/movable", true), Set("/steps/0/object", "pillar"), Erase("/steps/0/link"),
                    Set("/steps/1/object", "pillar")}),
               {R"(/steps/1/object: "pillar" is a cylinder and has no joints; move_joint needs an articulated URDF object)"}});

  // --- Names and limits from the models (the bundled URDFs, through the planner's importer).
  c.push_back({"pick_unknown_link", Set("/steps/0/link", "door_handel"),
               {std::string(R"(/steps/0/link: object "cabinet" has no link "door_handel" )") + kCabinetLinks}});
  c.push_back({"into_unknown_link", Set("/steps/4/into", "cabinet/shelve"),
               {std::string(R"(/steps/4/into: object "cabinet" has no link "shelve" )") + kCabinetLinks}});
  c.push_back({"move_joint_unknown_joint", Set("/steps/1/joint", "door"),
               {R"(/steps/1/joint: object "cabinet" has no joint "door" (joints: door_hinge))"}});
  c.push_back({"move_joint_fixed_joint", Set("/steps/1/joint", "shelf_mount"),
               {R"(/steps/1/joint: joint "shelf_mount" of object "cabinet" is fixed and has no value (joints: door_hinge))"}});
  c.push_back({"move_joint_beyond_limits", Set("/steps/1/to", 2.5),
               {R"(/steps/1/to: 2.5 is outside the limits of joint "door_hinge" [0, 2] rad)"}});
  c.push_back({"move_joint_does_not_move_grasped_link", Set("/steps/0/link", "shelf"),
               {R"(/steps/1/joint: joint "door_hinge" does not move the grasped link "shelf" (joints that do: none); pick a link that the joint moves)"}});
  c.push_back({"pick_fixed_urdf_object", Set("/scene/2/fixed", true),
               {R"(/steps/3/object: "toy" is fixed and cannot be picked (movable objects: cabinet; remove "fixed": true to carry it))"}});
  c.push_back({"pick_fixed_object_at_its_base", All({Set("/scene/1/fixed", true), Set("/steps/0/link", "shelf")}),
               {R"(/steps/0/link: "cabinet" is fixed, so only a link that one of its joints moves can be picked (door, door_handle, door_handle_grasp))"}});
  c.push_back({"start_joint_unknown", Set("/start/joints/arm_9", 0),
               {std::string(R"(/start/joints/arm_9: the robot has no joint "arm_9" )") + kRobotJoints}});
  c.push_back({"start_joint_fixed", Set("/start/joints/gripper_mount", 0),
               {std::string(R"(/start/joints/gripper_mount: joint "gripper_mount" of the robot is fixed and has no value )") +
                kRobotJoints}});
  c.push_back({"start_joint_mimic", Set("/start/joints/gripper_mimic", 0.01),
               {R"(/start/joints/gripper_mimic: joint "gripper_mimic" of the robot follows joint "gripper" (a mimic joint); set "gripper" instead)"}});
  c.push_back({"start_joint_beyond_limits", Set("/start/joints/arm_1", 3.0),
               {R"(/start/joints/arm_1: 3 is outside the limits of joint "arm_1" [-1.75, 1.75] rad)"}});
  c.push_back({"start_gripper_beyond_limits", Set("/start/joints/gripper", 0.05),
               {R"(/start/joints/gripper: 0.05 is outside the limits of joint "gripper" [0.002, 0.0175] m)"}});
  c.push_back({"object_joint_unknown", Set("/scene/1/joints/hinge", 0),
               {R"(/scene/1/joints/hinge: object "cabinet" has no joint "hinge" (joints: door_hinge))"}});
  c.push_back({"object_joint_beyond_limits", Set("/scene/1/joints/door_hinge", -0.5),
               {R"(/scene/1/joints/door_hinge: -0.5 is outside the limits of joint "door_hinge" [0, 2] rad)"}});
  c.push_back({"robot_end_effector_unknown",
               Set("/robot", Json{{"urdf", "package://uamp/models/uam.urdf"}, {"end_effector", "tool0"}}),
               {std::string(R"(/robot/end_effector: the robot has no link "tool0" )") + kRobotLinks}});
  c.push_back({"robot_gripper_joint_fixed",
               Set("/robot", Json{{"urdf", "package://uamp/models/uam.urdf"}, {"gripper_joint", "ee_joint"}}),
               {std::string(R"(/robot/gripper_joint: joint "ee_joint" of the robot is fixed and has no value )") +
                kRobotJoints}});
  c.push_back({"urdf_cannot_be_imported", Set("/scene/2/urdf", "package://uamp/tests/proto/data/broken.urdf"),
               {R"(/scene/2/urdf: cannot import "package://uamp/tests/proto/data/broken.urdf": line 7: joint 'hinge': parent link 'bsae' does not exist)"}});
  return c;
}

}  // namespace

Json BaseTask() {
  return Json::parse(R"({
  "format": "uamp.task/1",
  "name": "cabinet",
  "robot": "uam",
  "start": {"base": {"xyz": [0, 0, 1.0], "rpy": [0, 0, 0]}, "joints": {"arm_1": 0.0}},
  "scene": [
    {"name": "floor", "box": {"size": [8, 8, 0.02]}, "pose": {"xyz": [0, 0, -0.01]}},
    {"name": "cabinet", "urdf": "package://uamp/models/objects/cabinet.urdf", "pose": {"xyz": [1.5, 0, 0]}, "joints": {"door_hinge": 0.0}},
    {"name": "toy", "urdf": "package://uamp/models/objects/toy.urdf", "pose": {"xyz": [0.6, 0.8, 0.75]}},
    {"name": "pillar", "cylinder": {"radius": 0.1, "length": 2.0}, "pose": {"xyz": [0.8, -0.5, 1.0]}}
  ],
  "steps": [
    {"action": "pick", "object": "cabinet", "link": "door_handle"},
    {"action": "move_joint", "object": "cabinet", "joint": "door_hinge", "to": 1.57},
    {"action": "release"},
    {"action": "pick", "object": "toy"},
    {"action": "place", "object": "toy", "pose": {"xyz": [1.45, 0, 0.55]}, "into": "cabinet/shelf"},
    {"action": "pick", "object": "cabinet", "link": "door_handle"},
    {"action": "move_joint", "object": "cabinet", "joint": "door_hinge", "to": 0.0},
    {"action": "release"}
  ],
  "planner": {"seed": 1}
})");
}

const std::vector<RuleCase>& RuleCases() {
  static const std::vector<RuleCase> cases = MakeCases();
  return cases;
}

}  // namespace uamp::test
