// The scene of a task (its robot, models, start state and warnings) and the map of a trajectory's
// variables onto the robot and the objects.

#include "uamp/model_io/scene.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <unistd.h>

#include "test_util.h"
#include "uamp/model/plan_variables.h"
#include "uamp/model_io/urdf.h"

namespace uamp::planner {
namespace {

// The bundled UAM with its declaration, a cabinet (URDF) and a box, every model carried.
Task LoadedTask() {
  Task task;
  task.robot.urdf_path = test::SourceDir() + "/models/uam.urdf";
  const UrdfImport robot = LoadUrdfFile(task.robot.urdf_path);
  task.robot.model = robot.model;
  task.robot.end_effector = robot.robot.end_effector;
  task.robot.gripper_joint = robot.robot.gripper_joint;
  task.robot.arm_joints = robot.robot.arm_joints;
  task.start.X_WB.translation() << 0.5, -0.25, 1.25;
  task.start.joints = {{"arm_2", 0.3}, {"gripper", 0.01}};
  SceneObject cabinet;
  cabinet.name = "cabinet";
  cabinet.kind = ObjectKind::kUrdf;
  cabinet.urdf_path = test::SourceDir() + "/models/objects/cabinet.urdf";
  cabinet.model = LoadUrdfFile(cabinet.urdf_path).model;
  cabinet.X_WO.translation() << 1.5, 0, 0;
  cabinet.joints = {{"door_hinge", -0.2}, {"no_such_joint", 1.0}};
  task.scene.push_back(cabinet);
  SceneObject box;
  box.name = "box";
  box.kind = ObjectKind::kBox;
  box.box_size << 0.1, 0.2, 0.3;
  box.X_WO.translation() << 0, 1, 0.15;
  box.movable = true;
  task.scene.push_back(box);
  task.warnings = {"first task warning", "second task warning"};
  return task;
}

int QIndex(const Model& model, const std::string& joint) {
  return model.joint(*model.FindJoint(joint)).q_index;
}

TEST(InstantiateScene, SharesTheTasksModelsAndSetsTheStartState) {
  const Task task = LoadedTask();
  const SceneInstance scene = InstantiateScene(task);
  EXPECT_EQ(scene.robot.model, task.robot.model);
  EXPECT_EQ(scene.robot.end_effector_link, "ee_link");
  EXPECT_EQ(scene.robot.gripper_joint, "gripper");
  EXPECT_EQ(scene.robot.arm_joints, (std::vector<std::string>{"arm_1", "arm_2", "arm_3"}));
  EXPECT_TRUE(scene.start.X_W_base.isApprox(task.start.X_WB, 0.0));
  Eigen::VectorXd q = task.robot.model->HomePositions();
  q[QIndex(*task.robot.model, "arm_2")] = 0.3;
  q[QIndex(*task.robot.model, "gripper")] = 0.01;
  EXPECT_TRUE(scene.start.robot_q == q);
  EXPECT_TRUE(scene.start.held.empty());
  ASSERT_EQ(scene.start.objects.size(), 2u);
  const ObjectState& cabinet = scene.start.objects[0];
  EXPECT_EQ(cabinet.name, "cabinet");
  EXPECT_EQ(cabinet.model, task.scene[0].model);
  EXPECT_EQ(cabinet.q[QIndex(*cabinet.model, "door_hinge")], -0.2);
  EXPECT_EQ(cabinet.parent_object, -1);
  EXPECT_TRUE(cabinet.X_P_root.isApprox(task.scene[0].X_WO, 0.0));
  EXPECT_FALSE(cabinet.movable);
  const ObjectState& box = scene.start.objects[1];
  EXPECT_EQ(box.model->num_links(), 1);
  EXPECT_EQ(box.model->link(0).name, "box");
  EXPECT_EQ(box.model->link(0).inertial.mass, 0.1) << "SingleLinkObjectModel's nominal mass";
  EXPECT_TRUE(box.movable);
  EXPECT_EQ(scene.warnings, task.warnings);
}

TEST(InstantiateScene, ImportsWhatTheTaskDoesNotCarryWithItsWarningsInOrder) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("uamp_scene_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string urdf = (dir / "thing.urdf").string();
  std::ofstream(urdf) << R"(<robot name="thing">
  <link name="base"><visual><geometry><mesh filename="missing.obj"/></geometry></visual></link>
  <link name="lid"/>
  <joint name="hinge" type="revolute"><parent link="base"/><child link="lid"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>)";
  Task task = LoadedTask();
  task.robot.model = nullptr;
  task.robot.end_effector.clear();
  task.robot.gripper_joint.clear();
  task.robot.arm_joints.clear();
  SceneObject thing;
  thing.name = "thing";
  thing.kind = ObjectKind::kUrdf;
  thing.urdf_path = urdf;
  thing.joints = {{"hinge", 0.5}};
  task.scene.push_back(thing);
  const SceneInstance scene = InstantiateScene(task);
  std::filesystem::remove_all(dir);
  ASSERT_NE(scene.robot.model, nullptr);
  EXPECT_EQ(scene.robot.end_effector_link, "ee_link") << "the URDF's declaration";
  EXPECT_EQ(scene.robot.gripper_joint, "gripper");
  EXPECT_EQ(scene.robot.arm_joints, (std::vector<std::string>{"arm_1", "arm_2", "arm_3"}));
  const ObjectState& loaded = scene.start.objects.at(2);
  EXPECT_EQ(loaded.q[QIndex(*loaded.model, "hinge")], 0.5);
  ASSERT_EQ(scene.warnings.size(), 3u);
  EXPECT_EQ(scene.warnings[0], "first task warning");
  EXPECT_EQ(scene.warnings[1], "second task warning");
  EXPECT_EQ(scene.warnings[2].rfind("thing: ", 0), 0u) << scene.warnings[2];
  EXPECT_NE(scene.warnings[2].find("missing.obj"), std::string::npos) << scene.warnings[2];
}

TEST(InstantiateScene, ErrorsNameWhatIsWrong) {
  Task task = LoadedTask();
  task.start.joints["arm_9"] = 0.0;
  try {
    InstantiateScene(task);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "the robot has no joint 'arm_9' to start from");
  }
  task = LoadedTask();
  task.start.joints["ee_joint"] = 0.0;  // fixed: no q entry
  EXPECT_THROW(InstantiateScene(task), std::invalid_argument);
  task = LoadedTask();
  task.robot.end_effector.clear();
  try {
    InstantiateScene(task);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "the robot declares no end-effector link");
  }
}

const std::vector<std::string> kNames = {"base_x",   "base_y",          "base_z",  "base_roll",
                                         "base_pitch", "base_yaw",       "arm_1",   "arm_2",
                                         "arm_3",    "gripper",         "cabinet/door_hinge"};

TEST(PlanVariableMap, ByNamesAloneFindsTheBaseAndClassifiesTheRest) {
  const PlanVariableMap map({"arm_1", "base_yaw", "base_x", "cabinet/door_hinge", "base_x"});
  EXPECT_EQ(map.num_variables(), 5);
  EXPECT_EQ(map.base_variables(), (std::array<int, 6>{2, -1, -1, -1, -1, 1}));
  EXPECT_EQ(map.Find("base_x"), 2) << "the first of two";
  EXPECT_EQ(map.Find("arm_1"), 0);
  EXPECT_EQ(map.Find("arm_2"), -1);
  EXPECT_EQ(map.variables()[0].kind, PlanVariable::Kind::kRobot);
  EXPECT_EQ(map.variables()[0].index, -1);
  EXPECT_EQ(map.variables()[1].kind, PlanVariable::Kind::kBase);
  EXPECT_EQ(map.variables()[1].index, 5);
  EXPECT_EQ(map.variables()[3].kind, PlanVariable::Kind::kObject);
  EXPECT_EQ(map.FirstUnresolved(), -1);
}

TEST(PlanVariableMap, ResolvedMapWritesEveryValueWhereItBelongs) {
  const SceneInstance scene = InstantiateScene(LoadedTask());
  const PlanVariableMap map = scene.MapPlanVariables(kNames);
  ASSERT_EQ(map.FirstUnresolved(), -1);
  const Model& robot = *scene.robot.model;
  EXPECT_EQ(map.variables()[7].index, QIndex(robot, "arm_2"));
  EXPECT_EQ(map.variables()[10].object, 0);
  EXPECT_EQ(map.variables()[10].index,
            QIndex(*scene.start.objects[0].model, "door_hinge"));
  Eigen::VectorXd x(kNames.size());
  for (int i = 0; i < x.size(); ++i) x[i] = 0.1 * (i + 1);
  Eigen::Matrix<double, 6, 1> base = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::VectorXd robot_q = scene.start.robot_q;
  std::vector<ObjectState> objects = scene.start.objects;
  map.Apply(x, &base, &robot_q, &objects);
  EXPECT_TRUE(base == x.head<6>()) << base.transpose();
  Eigen::VectorXd expected = scene.start.robot_q;
  for (int i = 6; i < 10; ++i) expected[QIndex(robot, kNames[i])] = x[i];
  EXPECT_TRUE(robot_q == expected) << "the gimbals keep their values";
  EXPECT_EQ(objects[0].q[map.variables()[10].index], x[10]);
  EXPECT_EQ(objects[1].q.size(), 0);
  // Null targets are skipped.
  Eigen::VectorXd untouched = scene.start.robot_q;
  map.Apply(x, nullptr, &untouched, nullptr);
  EXPECT_TRUE(untouched == expected);
}

TEST(PlanVariableMap, UnresolvedVariablesSayWhy) {
  const SceneInstance scene = InstantiateScene(LoadedTask());
  const auto problem = [&](const std::string& name) {
    std::vector<std::string> names = kNames;
    names[8] = name;
    const PlanVariableMap map = scene.MapPlanVariables(names);
    EXPECT_EQ(map.FirstUnresolved(), 8) << name;
    EXPECT_EQ(map.variables()[8].index, -1) << name;
    return map.variables()[8].problem;
  };
  EXPECT_EQ(problem("no_such_joint"), "the plan moves 'no_such_joint', which is no joint of the robot");
  EXPECT_EQ(problem("ee_joint"), "the plan moves 'ee_joint', which is no joint of the robot");
  EXPECT_EQ(problem("nothing/door_hinge"),
            "the plan moves 'nothing/door_hinge' but the task has no object 'nothing'");
  EXPECT_EQ(problem("cabinet/shelf_mount"),
            "the plan moves 'cabinet/shelf_mount', which is no joint of the object");
  EXPECT_EQ(problem("box/anything"), "the plan moves 'box/anything', which is no joint of the object");
}

}  // namespace
}  // namespace uamp::planner
