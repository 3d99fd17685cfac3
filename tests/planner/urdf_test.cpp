// URDF import: the PartNet-Mobility assets, error messages that name the element, resource URIs,
// inertial rotation, mimic and the uamp extensions, mesh loading and convex pieces, the mesh cache,
// and a seeded fuzz test (bad input throws UrdfError, never crashes).

#include "uamp/model_io/urdf.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <thread>

#include "test_util.h"
#include "uamp/model/math.h"
#include "uamp/model_io/mesh.h"

namespace uamp::planner {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;

// ---------------------------------------------------------------------------------------------
// Helpers.

class TempDir {
 public:
  TempDir() {
    std::random_device device;
    path_ = fs::temp_directory_path() /
            ("uamp_urdf_test_" + std::to_string(::getpid()) + "_" + std::to_string(device()));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
};

void WriteFile(const std::string& path, const std::string& text) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream out(path, std::ios::binary);
  out << text;
  ASSERT_TRUE(out.good()) << path;
}

std::string Robot(const std::string& body) {
  return "<?xml version=\"1.0\"?>\n<robot name=\"r\">\n" + body + "</robot>\n";
}

// A unit cube [0,1]^3 as object `name`, vertex indices starting at `first` (OBJ is 1-based).
std::string ObjCube(const std::string& name, const Eigen::Vector3d& offset, int first) {
  std::ostringstream s;
  s << "o " << name << "\n";
  for (int i = 0; i < 8; ++i) {
    s << "v " << offset.x() + (i & 1) << " " << offset.y() + ((i >> 1) & 1) << " "
      << offset.z() + ((i >> 2) & 1) << "\n";
  }
  const int faces[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                            {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& f : faces) {
    s << "f " << first + f[0] << " " << first + f[1] << " " << first + f[2] << "\n";
  }
  return s.str();
}

// The error LoadUrdfString throws for `xml`; a test failure when it does not throw UrdfError.
struct CaughtError {
  std::string what;
  std::string element;
  int line = 0;
};
CaughtError ErrorOf(const std::string& xml, const UrdfImportOptions& options = {}) {
  try {
    LoadUrdfString(xml, fs::temp_directory_path().string(), options, "test.urdf");
  } catch (const UrdfError& e) {
    return {e.what(), e.element(), e.line()};
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected UrdfError, got another exception: " << e.what() << "\n" << xml;
    return {};
  }
  ADD_FAILURE() << "expected UrdfError for:\n" << xml;
  return {};
}

const Shape* FindShapeWithMesh(const Link& link, const std::string& file_suffix) {
  for (const Shape& shape : link.visuals) {
    if (shape.geometry.mesh_file.ends_with(file_suffix)) return &shape;
  }
  return nullptr;
}

// Every vertex of the hull and every point of `points` on the inner side of every face plane
// (within 1e-9 of the hull's size), faces outward (positive volume), closed and consistently
// oriented (every directed edge once, its reverse once), hull vertices taken from `points`.
::testing::AssertionResult IsConvexHullOf(const TriangleMesh& hull,
                                          const std::vector<Eigen::Vector3d>& points) {
  if (hull.triangles.size() < 4) return ::testing::AssertionFailure() << "fewer than 4 faces";
  Eigen::Vector3d lo = hull.vertices.front(), hi = hull.vertices.front();
  for (const Eigen::Vector3d& v : hull.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const double size = (hi - lo).norm();
  const double tolerance = 1e-9 * size;
  std::map<std::pair<int, int>, int> edges;
  double volume = 0.0;
  for (const Eigen::Vector3i& t : hull.triangles) {
    const Eigen::Vector3d& a = hull.vertices[t[0]];
    const Eigen::Vector3d& b = hull.vertices[t[1]];
    const Eigen::Vector3d& c = hull.vertices[t[2]];
    volume += a.dot(b.cross(c)) / 6.0;
    for (int k = 0; k < 3; ++k) ++edges[{t[k], t[(k + 1) % 3]}];
    Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() <= 1e-12 * size * size) continue;  // Zero-area facet: no plane to test.
    n.normalize();
    for (const Eigen::Vector3d& v : hull.vertices) {
      if (n.dot(v - a) > tolerance) {
        return ::testing::AssertionFailure()
               << "hull vertex " << v.transpose() << " is " << n.dot(v - a)
               << " outside a face (tolerance " << tolerance << ")";
      }
    }
    for (const Eigen::Vector3d& p : points) {
      if (n.dot(p - a) > tolerance) {
        return ::testing::AssertionFailure()
               << "source point " << p.transpose() << " is " << n.dot(p - a)
               << " outside a face (tolerance " << tolerance << ")";
      }
    }
  }
  if (!(volume > 0.0)) return ::testing::AssertionFailure() << "volume " << volume << " <= 0";
  for (const auto& [edge, count] : edges) {
    const auto reverse = edges.find({edge.second, edge.first});
    if (count != 1 || reverse == edges.end() || reverse->second != 1) {
      return ::testing::AssertionFailure()
             << "edge " << edge.first << "-" << edge.second << " used " << count
             << " times; not a closed, consistently oriented surface";
    }
  }
  for (const Eigen::Vector3d& v : hull.vertices) {
    bool found = false;
    for (const Eigen::Vector3d& p : points) found = found || p == v;
    if (!found)
      return ::testing::AssertionFailure() << "hull vertex " << v.transpose() << " is new";
  }
  return ::testing::AssertionSuccess();
}

std::string PartNet(const std::string& asset) {
  return test::SharedAssetsDir() + "/partnet-mobility/" + asset + "/mobility.urdf";
}

const Joint& JointNamed(const Model& model, const std::string& name) {
  const std::optional<int> j = model.FindJoint(name);
  EXPECT_TRUE(j.has_value()) << name;
  return model.joint(j.value_or(0));
}

const Link& LinkNamed(const Model& model, const std::string& name) {
  const std::optional<int> l = model.FindLink(name);
  EXPECT_TRUE(l.has_value()) << name;
  return model.link(l.value_or(0));
}

// ---------------------------------------------------------------------------------------------
// PartNet-Mobility assets.

TEST(UrdfPartNet, CabinetLoadsWithoutWarnings) {
  const UrdfImport import = LoadUrdfFile(PartNet("cabinet_48479"));
  EXPECT_TRUE(import.warnings.empty()) << ::testing::PrintToString(import.warnings);
  const Model& model = *import.model;
  ASSERT_TRUE(model.finalized());
  EXPECT_EQ(model.name(), "partnet_c5212968cd5ef1dc3c6e7539caf3791c");
  EXPECT_EQ(model.num_links(), 4);
  EXPECT_EQ(model.num_joints(), 3);
  EXPECT_EQ(model.num_positions(), 2);
  EXPECT_EQ(model.link(model.root_link()).name, "base");

  // Values as written in mobility.urdf.
  const Joint& j0 = JointNamed(model, "joint_0");
  EXPECT_EQ(j0.type, JointType::kPrismatic);
  EXPECT_EQ(model.link(j0.parent_link).name, "link_2");
  EXPECT_EQ(model.link(j0.child_link).name, "link_0");
  EXPECT_TRUE(test::MatricesNear(j0.axis_J, Eigen::Vector3d(-1, 0, 0), 0.0));
  EXPECT_DOUBLE_EQ(j0.limits.lower, -0.1200000000000001);
  EXPECT_DOUBLE_EQ(j0.limits.upper, 0.536);
  EXPECT_EQ(j0.limits.velocity, 0.0);  // Not given in the file.
  EXPECT_EQ(j0.limits.effort, 0.0);
  const Joint& j1 = JointNamed(model, "joint_1");
  EXPECT_EQ(j1.type, JointType::kPrismatic);
  EXPECT_TRUE(test::MatricesNear(j1.axis_J, Eigen::Vector3d(1, 0, 0), 0.0));
  EXPECT_DOUBLE_EQ(j1.limits.lower, 0.0);
  EXPECT_DOUBLE_EQ(j1.limits.upper, 0.6600000000000001);
  const Joint& j2 = JointNamed(model, "joint_2");
  EXPECT_EQ(j2.type, JointType::kFixed);
  EXPECT_EQ(model.link(j2.parent_link).name, "base");
  EXPECT_TRUE(test::MatricesNear(
      j2.X_PJ.linear(), RotationFromRpy({1.570796326794897, 0, -1.570796326794897}), 1e-15));
  EXPECT_TRUE(test::MatricesNear(j2.X_PJ.translation(), Eigen::Vector3d::Zero(), 0.0));

  // Every shape is a mesh that loaded, with its convex pieces.
  const std::map<std::string, int> shapes{
      {"base", 0}, {"link_0", 2}, {"link_1", 2}, {"link_2", 13}};
  for (const auto& [name, count] : shapes) {
    const Link& link = LinkNamed(model, name);
    ASSERT_EQ(static_cast<int>(link.visuals.size()), count) << name;
    ASSERT_EQ(static_cast<int>(link.collisions.size()), count) << name;
    for (const Shape& shape : link.collisions) {
      EXPECT_EQ(shape.geometry.type, GeometryType::kMesh);
      ASSERT_NE(shape.geometry.mesh, nullptr) << shape.geometry.mesh_file;
      EXPECT_GT(shape.geometry.mesh->triangles.size(), 0u);
      EXPECT_FALSE(shape.geometry.convex_pieces.empty()) << shape.geometry.mesh_file;
      EXPECT_TRUE(fs::path(shape.geometry.mesh_file).is_absolute());
    }
  }
  EXPECT_EQ(LinkNamed(model, "link_2").visuals[0].name, "shelf-8");
  EXPECT_THAT(LinkNamed(model, "link_2").visuals[0].geometry.mesh_file,
              HasSubstr("cabinet_48479/textured_objs/original-5.obj"));
}

TEST(UrdfPartNet, DoorWarnsOnceForEachMissingMeshAndLoads) {
  const UrdfImport import = LoadUrdfFile(PartNet("door_8966"));
  ASSERT_EQ(import.warnings.size(), 2u) << ::testing::PrintToString(import.warnings);
  // The file names new-1.obj and new-2.obj (visual and collision of link_1): neither exists.
  // Each names the line of its first <mesh> element (93 and 105 in the file).
  EXPECT_THAT(import.warnings[0],
              AllOf(HasSubstr("door_8966/mobility.urdf:93: link 'link_1'"),
                    HasSubstr("textured_objs/new-1.obj"), HasSubstr("does not exist")));
  EXPECT_THAT(import.warnings[1],
              AllOf(HasSubstr("door_8966/mobility.urdf:105: link 'link_1'"),
                    HasSubstr("textured_objs/new-2.obj"), HasSubstr("does not exist")));

  const Model& model = *import.model;
  EXPECT_EQ(model.num_links(), 4);
  EXPECT_EQ(model.num_joints(), 3);
  EXPECT_EQ(model.num_positions(), 2);
  EXPECT_EQ(model.PositionNames(), (std::vector<std::string>{"joint_1", "joint_2"}));

  const Joint& j0 = JointNamed(model, "joint_0");
  EXPECT_EQ(j0.type, JointType::kFixed);
  EXPECT_TRUE(test::MatricesNear(
      j0.X_PJ.linear(), RotationFromRpy({1.570796326794897, 0, -1.570796326794897}), 1e-15));
  const Joint& j1 = JointNamed(model, "joint_1");
  EXPECT_EQ(j1.type, JointType::kRevolute);
  EXPECT_EQ(model.link(j1.parent_link).name, "link_0");
  EXPECT_EQ(model.link(j1.child_link).name, "link_1");
  EXPECT_TRUE(test::MatricesNear(j1.axis_J, Eigen::Vector3d(0, -1, 0), 0.0));
  EXPECT_DOUBLE_EQ(j1.limits.lower, 0.0);
  EXPECT_DOUBLE_EQ(j1.limits.upper, 1.5707963267948966);
  EXPECT_TRUE(test::MatricesNear(
      j1.X_PJ.translation(),
      Eigen::Vector3d(-0.4066634119514137, 0.8931909999999998, 0.003700144325522514), 0.0));
  EXPECT_TRUE(test::MatricesNear(j1.X_PJ.linear(), Eigen::Matrix3d::Identity(), 0.0));
  const Joint& j2 = JointNamed(model, "joint_2");
  EXPECT_EQ(j2.type, JointType::kContinuous);
  EXPECT_TRUE(test::MatricesNear(j2.axis_J, Eigen::Vector3d(0, 0, 1), 0.0));
  EXPECT_EQ(j2.limits.lower, -std::numeric_limits<double>::infinity());
  EXPECT_EQ(j2.limits.upper, std::numeric_limits<double>::infinity());

  const Link& link_1 = LinkNamed(model, "link_1");
  ASSERT_EQ(link_1.visuals.size(), 16u);
  ASSERT_EQ(link_1.collisions.size(), 16u);
  EXPECT_TRUE(test::MatricesNear(
      link_1.visuals[0].X_LG.translation(),
      Eigen::Vector3d(0.4066634119514137, -0.8931909999999998, -0.003700144325522514), 0.0));
  // The missing meshes keep their path and have no mesh; the others loaded.
  const Shape* missing = FindShapeWithMesh(link_1, "textured_objs/new-1.obj");
  ASSERT_NE(missing, nullptr);
  EXPECT_EQ(missing->geometry.mesh, nullptr);
  EXPECT_TRUE(missing->geometry.convex_pieces.empty());
  const Shape* present = FindShapeWithMesh(link_1, "textured_objs/original-7.obj");
  ASSERT_NE(present, nullptr);
  EXPECT_NE(present->geometry.mesh, nullptr);
  // new-0.obj is one flat piece: it loads, but has no convex piece.
  const Shape* flat = FindShapeWithMesh(link_1, "textured_objs/new-0.obj");
  ASSERT_NE(flat, nullptr);
  ASSERT_NE(flat->geometry.mesh, nullptr);
  EXPECT_TRUE(flat->geometry.convex_pieces.empty());
}

TEST(UrdfPartNet, DoorInStrictModeThrowsNamingTheMissingFile) {
  UrdfImportOptions strict;
  strict.strict = true;
  try {
    LoadUrdfFile(PartNet("door_8966"), strict);
    FAIL() << "strict import of door_8966 should throw";
  } catch (const UrdfError& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("textured_objs/new-1.obj"), HasSubstr("does not exist"),
                                HasSubstr("door_8966/mobility.urdf")));
    EXPECT_EQ(e.element(), "link 'link_1'");
    EXPECT_EQ(e.line(), 93);
  }
}

TEST(UrdfPartNet, WithoutMeshLoadingThereAreNoWarnings) {
  UrdfImportOptions options;
  options.load_meshes = false;
  const UrdfImport import = LoadUrdfFile(PartNet("door_8966"), options);
  EXPECT_TRUE(import.warnings.empty()) << ::testing::PrintToString(import.warnings);
  const Link& link_1 = LinkNamed(*import.model, "link_1");
  for (const Shape& shape : link_1.visuals) {
    EXPECT_EQ(shape.geometry.mesh, nullptr);
    EXPECT_TRUE(fs::path(shape.geometry.mesh_file).is_absolute());
  }
}

TEST(UrdfPartNet, ConvexPiecesAreConvexAndContainTheirSourcePieces) {
  int hulls = 0;
  for (const std::string asset : {"cabinet_48479", "door_8966"}) {
    const fs::path folder = fs::path(PartNet(asset)).parent_path() / "textured_objs";
    for (const fs::directory_entry& entry : fs::directory_iterator(folder)) {
      if (entry.path().extension() != ".obj") continue;
      const std::shared_ptr<const MeshAsset> mesh = LoadMesh(entry.path().string());
      ASSERT_EQ(mesh->convex_pieces.size(), mesh->convex_piece_source.size());
      for (std::size_t i = 0; i < mesh->convex_pieces.size(); ++i) {
        const TriangleMesh& piece = *mesh->pieces.at(mesh->convex_piece_source[i]);
        ASSERT_TRUE(IsConvexHullOf(*mesh->convex_pieces[i], piece.vertices))
            << entry.path() << " piece " << mesh->convex_piece_source[i];
        ++hulls;
      }
    }
  }
  EXPECT_GT(hulls, 30);
}

// ---------------------------------------------------------------------------------------------
// The bundled robot, through package://uamp/.

TEST(UrdfBundled, UamLoadsWithPassiveGimbalsAndTheRobotDeclaration) {
  UrdfImportOptions options;
  options.package_root = test::SourceDir();
  options.strict = true;
  const std::string path = ResolveResourceUri("package://uamp/models/uam.urdf", "", options);
  EXPECT_EQ(path, fs::path(test::SourceDir() + "/models/uam.urdf").lexically_normal().string());
  const UrdfImport import = LoadUrdfFile(path, options);
  EXPECT_TRUE(import.warnings.empty()) << ::testing::PrintToString(import.warnings);
  const Model& model = *import.model;
  EXPECT_EQ(model.link(model.root_link()).name, "base_link");
  EXPECT_NEAR(model.TotalMass(), 1.21, 1e-12);

  EXPECT_EQ(import.robot.end_effector, "ee_link");
  EXPECT_EQ(import.robot.gripper_joint, "gripper");
  EXPECT_EQ(import.robot.arm_joints, (std::vector<std::string>{"arm_1", "arm_2", "arm_3"}));

  // Generator i: tilt α_i about x at d_i = Rz(ψ_i)[0.21, 0, 0] with yaw ψ_i, then twist β_i about y.
  for (int i = 1; i <= 4; ++i) {
    const double psi = M_PI / 4 + (i - 1) * M_PI / 2;
    const Joint& tilt = JointNamed(model, "gen" + std::to_string(i) + "_tilt");
    const Joint& twist = JointNamed(model, "gen" + std::to_string(i) + "_twist");
    EXPECT_TRUE(tilt.passive);
    EXPECT_TRUE(twist.passive);
    EXPECT_EQ(tilt.type, JointType::kRevolute);
    EXPECT_EQ(model.link(tilt.parent_link).name, "base_link");
    EXPECT_EQ(model.link(tilt.child_link).name, "gen" + std::to_string(i) + "_gimbal");
    EXPECT_TRUE(test::MatricesNear(tilt.axis_J, Eigen::Vector3d::UnitX(), 0.0));
    EXPECT_TRUE(test::MatricesNear(twist.axis_J, Eigen::Vector3d::UnitY(), 0.0));
    EXPECT_TRUE(test::MatricesNear(tilt.X_PJ.translation(),
                                   Eigen::Vector3d(0.21 * std::cos(psi), 0.21 * std::sin(psi), 0),
                                   1e-11));
    EXPECT_TRUE(test::MatricesNear(tilt.X_PJ.linear(), RotationFromRpy({0, 0, psi}), 1e-11));
    EXPECT_EQ(model.link(twist.child_link).inertial.mass, 0.222);
  }
  for (const Joint& joint : model.joints()) {
    const bool gimbal = joint.name.ends_with("_tilt") || joint.name.ends_with("_twist");
    EXPECT_EQ(joint.passive, gimbal) << joint.name;
  }
  const Joint& gripper = JointNamed(model, "gripper");
  EXPECT_EQ(gripper.type, JointType::kPrismatic);
  EXPECT_DOUBLE_EQ(gripper.limits.lower, 0.002);
  EXPECT_DOUBLE_EQ(gripper.limits.upper, 0.0175);
  // The end-effector frame hangs on a fixed joint.
  const Link& ee = LinkNamed(model, "ee_link");
  ASSERT_GE(ee.parent_joint, 0);
  EXPECT_EQ(model.joint(ee.parent_joint).type, JointType::kFixed);
}

// ---------------------------------------------------------------------------------------------
// Errors that name the element.

TEST(UrdfErrors, MalformedXmlReportsTheLine) {
  const CaughtError e = ErrorOf(
      "<?xml version=\"1.0\"?>\n<robot name=\"r\">\n  <link name=\"a\">\n"
      "  <joint name=\"j\">\n</robot>\n");
  EXPECT_GT(e.line, 2);
  EXPECT_THAT(e.what, AllOf(HasSubstr("test.urdf:" + std::to_string(e.line) + ":"),
                            HasSubstr("malformed XML")));
  const CaughtError unclosed = ErrorOf("<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\"");
  EXPECT_EQ(unclosed.line, 3);
  EXPECT_THAT(unclosed.what, HasSubstr("test.urdf:3: malformed XML"));
  const CaughtError empty = ErrorOf("");
  EXPECT_THAT(empty.what, HasSubstr("malformed XML"));
}

TEST(UrdfErrors, FileErrorsNameTheFile) {
  try {
    LoadUrdfFile("/nonexistent/robot.urdf");
    FAIL();
  } catch (const UrdfError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/robot.urdf: URDF file does not exist"));
  }
  TempDir dir;
  WriteFile(dir / "bad.urdf", "<robot name='x'><link name='a'>");
  try {
    LoadUrdfFile(dir / "bad.urdf");
    FAIL();
  } catch (const UrdfError& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr(dir / "bad.urdf"), HasSubstr("malformed XML")));
    EXPECT_EQ(e.file(), dir / "bad.urdf");
  }
}

TEST(UrdfErrors, MissingParentLink) {
  const CaughtError e =
      ErrorOf(Robot("<link name=\"a\"/>\n<link name=\"b\"/>\n<joint name=\"j2\" type=\"fixed\">\n"
                    "  <parent link=\"nope\"/>\n  <child link=\"b\"/>\n</joint>\n"));
  EXPECT_EQ(e.element, "joint 'j2'");
  EXPECT_EQ(e.line, 6);
  EXPECT_THAT(e.what, HasSubstr("test.urdf:6: joint 'j2': parent link 'nope' does not exist"));
}

TEST(UrdfErrors, MissingChildElement) {
  const CaughtError e = ErrorOf(
      Robot("<link name=\"a\"/>\n<joint name=\"j\" type=\"fixed\"><parent link=\"a\"/></joint>\n"));
  EXPECT_THAT(e.what, HasSubstr("joint 'j': has no <child> link"));
}

TEST(UrdfErrors, DuplicateLink) {
  const CaughtError e =
      ErrorOf(Robot("<link name=\"a\"/>\n<link name=\"b\"/>\n<link name=\"a\"/>\n"));
  EXPECT_EQ(e.element, "link 'a'");
  EXPECT_THAT(e.what,
              HasSubstr("test.urdf:5: link 'a': duplicate link name (first defined at line 3)"));
}

TEST(UrdfErrors, DuplicateJoint) {
  const CaughtError e = ErrorOf(
      Robot("<link name=\"a\"/><link name=\"b\"/><link name=\"c\"/>\n"
            "<joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>\n"
            "<joint name=\"j\" type=\"fixed\"><parent link=\"b\"/><child link=\"c\"/></joint>\n"));
  EXPECT_THAT(e.what, HasSubstr("joint 'j': duplicate joint name (first defined at line 4)"));
}

TEST(UrdfErrors, Cycle) {
  const CaughtError e = ErrorOf(
      Robot("<link name=\"root\"/><link name=\"a\"/><link name=\"b\"/><link name=\"c\"/>\n"
            "<joint name=\"j0\" type=\"fixed\"><parent link=\"root\"/><child link=\"a\"/></joint>\n"
            "<joint name=\"j1\" type=\"fixed\"><parent link=\"b\"/><child link=\"c\"/></joint>\n"
            "<joint name=\"j2\" type=\"fixed\"><parent link=\"c\"/><child link=\"b\"/></joint>\n"));
  EXPECT_EQ(e.element, "joint 'j1'");
  EXPECT_THAT(e.what,
              AllOf(HasSubstr("joint 'j1': closes a kinematic loop"), HasSubstr("c -> b -> c")));
  // A loop through every link (no root at all).
  const CaughtError all = ErrorOf(
      Robot("<link name=\"a\"/><link name=\"b\"/>\n"
            "<joint name=\"ab\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>\n"
            "<joint name=\"ba\" type=\"fixed\"><parent link=\"b\"/><child link=\"a\"/></joint>\n"));
  EXPECT_THAT(all.what, HasSubstr("joint 'ab': closes a kinematic loop"));
}

TEST(UrdfErrors, SecondParentAndTwoRoots) {
  const CaughtError second = ErrorOf(
      Robot("<link name=\"a\"/><link name=\"b\"/><link name=\"c\"/>\n"
            "<joint name=\"j1\" type=\"fixed\"><parent link=\"a\"/><child link=\"c\"/></joint>\n"
            "<joint name=\"j2\" type=\"fixed\"><parent link=\"b\"/><child link=\"c\"/></joint>\n"));
  EXPECT_THAT(second.what, HasSubstr("joint 'j2': link 'c' already has the parent joint 'j1'"));
  const CaughtError roots = ErrorOf(Robot("<link name=\"a\"/><link name=\"b\"/>\n"));
  EXPECT_THAT(roots.what, HasSubstr("robot: links 'a' and 'b' are both roots"));
}

TEST(UrdfErrors, UnknownPlanarAndFloatingJointTypes) {
  const auto joint = [](const std::string& type) {
    return Robot("<link name=\"a\"/><link name=\"b\"/>\n<joint name=\"j\" type=\"" + type +
                 "\"><parent link=\"a\"/><child link=\"b\"/></joint>\n");
  };
  EXPECT_THAT(ErrorOf(joint("hinge")).what,
              HasSubstr("test.urdf:4: joint 'j': unknown joint type 'hinge'"));
  EXPECT_THAT(ErrorOf(joint("planar")).what,
              HasSubstr("test.urdf:4: joint 'j': joint type 'planar' is not supported"));
  EXPECT_THAT(ErrorOf(joint("floating")).what,
              HasSubstr("joint 'j': joint type 'floating' is not supported"));
  const CaughtError no_type =
      ErrorOf(Robot("<link name=\"a\"/><link name=\"b\"/>\n<joint name=\"j\"><parent "
                    "link=\"a\"/><child link=\"b\"/></joint>\n"));
  EXPECT_THAT(no_type.what,
              HasSubstr("joint 'j': <joint> is missing the required attribute 'type'"));
}

TEST(UrdfErrors, MissingRequiredAttributes) {
  EXPECT_THAT(ErrorOf(Robot("<link/>\n")).what,
              HasSubstr("test.urdf:3: link: <link> is missing the required attribute 'name'"));
  EXPECT_THAT(ErrorOf("<robot><link name=\"a\"/></robot>").what,
              HasSubstr("robot: <robot> is missing the required attribute 'name'"));
  EXPECT_THAT(ErrorOf("<model name=\"x\"/>").what, HasSubstr("a URDF's root element is <robot>"));
  EXPECT_THAT(ErrorOf(Robot("")).what, HasSubstr("the robot has no <link>"));
  EXPECT_THAT(
      ErrorOf(Robot("<link name=\"a\"><visual><geometry><mesh/></geometry></visual></link>\n"))
          .what,
      HasSubstr("link 'a': <mesh> is missing the required attribute 'filename'"));
  EXPECT_THAT(
      ErrorOf(Robot("<link name=\"a\"><visual><geometry><box/></geometry></visual></link>\n")).what,
      HasSubstr("link 'a': <box> is missing the required attribute 'size'"));
  EXPECT_THAT(ErrorOf(Robot("<link name=\"a\"><visual><origin/></visual></link>\n")).what,
              HasSubstr("link 'a': <visual> has no <geometry>"));
  EXPECT_THAT(
      ErrorOf(Robot("<link name=\"a\"><inertial><mass value=\"1\"/></inertial></link>\n")).what,
      HasSubstr("link 'a': <inertial> has no <inertia>"));
  const std::string revolute_without_limit = Robot(
      "<link name=\"a\"/><link name=\"b\"/>\n<joint name=\"j\" type=\"revolute\"><parent "
      "link=\"a\"/><child link=\"b\"/></joint>\n");
  EXPECT_THAT(ErrorOf(revolute_without_limit).what,
              HasSubstr("joint 'j': a revolute joint needs a <limit>"));
}

TEST(UrdfErrors, BadNumbersNameTheElement) {
  const auto joint_origin = [](const std::string& xyz) {
    return Robot(
        "<link name=\"a\"/><link name=\"b\"/>\n<joint name=\"j\" type=\"fixed\"><parent "
        "link=\"a\"/><child link=\"b\"/>\n<origin xyz=\"" +
        xyz + "\"/></joint>\n");
  };
  for (const std::string bad : {"nan 0 0", "0 inf 0", "1 2", "1 2 3 4", "a b c", "1e999 0 0", ""}) {
    EXPECT_THAT(ErrorOf(joint_origin(bad)).what,
                AllOf(HasSubstr("test.urdf:5: joint 'j': <origin> attribute 'xyz' must be 3 "
                                "finite numbers"),
                      HasSubstr("got '" + bad + "'")))
        << bad;
  }
  const auto shape = [](const std::string& geometry) {
    return Robot("<link name=\"base\">\n<collision><geometry>" + geometry +
                 "</geometry></collision></link>\n");
  };
  EXPECT_THAT(ErrorOf(shape("<box size=\"1 0 1\"/>")).what,
              HasSubstr("test.urdf:4: link 'base': <box> attribute 'size' must be 3 positive "
                        "numbers, got '1 0 1'"));
  EXPECT_THAT(ErrorOf(shape("<box size=\"1 -2 1\"/>")).what,
              HasSubstr("link 'base': <box> attribute 'size' must be 3 positive numbers"));
  EXPECT_THAT(ErrorOf(shape("<sphere radius=\"0\"/>")).what,
              HasSubstr("link 'base': <sphere> attribute 'radius' must be 1 positive number"));
  EXPECT_THAT(ErrorOf(shape("<cylinder radius=\"-1\" length=\"1\"/>")).what,
              HasSubstr("link 'base': <cylinder> attribute 'radius' must be 1 positive number"));
  EXPECT_THAT(ErrorOf(shape("<cylinder radius=\"1\" length=\"nan\"/>")).what,
              HasSubstr("link 'base': <cylinder> attribute 'length' must be 1 positive number"));
  EXPECT_THAT(ErrorOf(shape("<mesh filename=\"x.obj\" scale=\"1 0 1\"/>")).what,
              HasSubstr("link 'base': <mesh> attribute 'scale' must be 3 positive numbers"));
  EXPECT_THAT(ErrorOf(shape("<capsule radius=\"1\" length=\"1\"/>")).what,
              HasSubstr("link 'base': unknown geometry type <capsule>"));
  EXPECT_THAT(
      ErrorOf(Robot("<link name=\"m\"><inertial><mass value=\"-1\"/><inertia ixx=\"1\" "
                    "ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>"))
          .what,
      HasSubstr("link 'm': <mass> attribute 'value' must be 1 non-negative finite number"));
  const std::string zero_axis = Robot(
      "<link name=\"a\"/><link name=\"b\"/>\n<joint name=\"j\" type=\"continuous\"><parent "
      "link=\"a\"/><child link=\"b\"/><axis xyz=\"0 0 0\"/></joint>\n");
  EXPECT_THAT(ErrorOf(zero_axis).what, HasSubstr("joint 'j': <axis> xyz must not be zero"));
  const std::string inverted_limits = Robot(
      "<link name=\"a\"/><link name=\"b\"/>\n<joint name=\"j\" type=\"prismatic\"><parent "
      "link=\"a\"/><child link=\"b\"/><limit lower=\"1\" upper=\"-1\"/></joint>\n");
  EXPECT_THAT(ErrorOf(inverted_limits).what, HasSubstr("joint 'j': <limit> lower 1"));
}

TEST(UrdfErrors, MimicOfAMissingOrFixedJoint) {
  const auto robot = [](const std::string& mimic_joint) {
    return Robot(
        "<link name=\"a\"/><link name=\"b\"/><link name=\"c\"/>\n"
        "<joint name=\"f\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>\n"
        "<joint name=\"m\" type=\"continuous\"><parent link=\"b\"/><child link=\"c\"/>"
        "<mimic joint=\"" +
        mimic_joint + "\"/></joint>\n");
  };
  EXPECT_THAT(ErrorOf(robot("ghost")).what,
              HasSubstr("joint 'm': mimics joint 'ghost', which does not exist"));
  EXPECT_THAT(ErrorOf(robot("f")).what, HasSubstr("joint 'm': mimics joint 'f', which is fixed"));
  EXPECT_THAT(ErrorOf(robot("m")).what, HasSubstr("joint 'm': mimics itself"));
}

TEST(UrdfErrors, UrdfdomOnlyProblemsAreReportedWithoutConsoleNoise) {
  // A <safety_controller> without k_velocity is left to urdfdom: its reasons become the message.
  const std::string xml = Robot(
      "<link name=\"a\"/><link name=\"b\"/>\n<joint name=\"j\" type=\"revolute\"><parent "
      "link=\"a\"/><child link=\"b\"/><limit lower=\"0\" upper=\"1\"/>"
      "<safety_controller soft_lower_limit=\"0\"/></joint>\n");
  // A malformed robot-level material only makes urdfdom complain: that becomes a warning.
  const std::string material =
      Robot("<material name=\"m\"><color rgba=\"1 2\"/></material>\n<link name=\"a\"/>\n");
  ::testing::internal::CaptureStderr();
  ::testing::internal::CaptureStdout();
  const CaughtError e = ErrorOf(xml);
  std::vector<std::string> warnings;
  try {
    warnings = LoadUrdfString(material, "/").warnings;
  } catch (const std::exception& error) {
    warnings = {std::string("threw: ") + error.what()};
  }
  const std::string err = ::testing::internal::GetCapturedStderr();
  const std::string out = ::testing::internal::GetCapturedStdout();
  EXPECT_THAT(e.what, AllOf(HasSubstr("test.urdf: urdfdom rejected the robot description"),
                            HasSubstr("no k_velocity"), HasSubstr("joint [j]")));
  ASSERT_FALSE(warnings.empty());
  EXPECT_THAT(warnings[0], AllOf(HasSubstr("urdfdom: "), HasSubstr("Material [m]")));
  EXPECT_EQ(err, "");
  EXPECT_EQ(out, "");
}

// ---------------------------------------------------------------------------------------------
// Resource URIs.

TEST(UrdfResources, ResolvePackageFileAndRelativeUris) {
  UrdfImportOptions options;
  options.package_root = "/data/uamp";
  EXPECT_EQ(ResolveResourceUri("package://uamp/models/uam.urdf", "/ignored", options),
            "/data/uamp/models/uam.urdf");
  EXPECT_EQ(ResolveResourceUri("package://uamp/a/../b.obj", "/ignored", options),
            "/data/uamp/b.obj");
  EXPECT_EQ(ResolveResourceUri("file:///abs/mesh%20one.obj", "/ignored", options),
            "/abs/mesh one.obj");
  EXPECT_EQ(ResolveResourceUri("file://localhost/abs/m.stl", "/ignored", options), "/abs/m.stl");
  EXPECT_EQ(ResolveResourceUri("meshes/../m.dae", "/robots/r", options), "/robots/r/m.dae");
  EXPECT_EQ(ResolveResourceUri("/abs/m.obj", "/robots/r", options), "/abs/m.obj");
  EXPECT_EQ(ResolveResourceUri("m.obj", "/robots/r/", options), "/robots/r/m.obj");

  const auto error = [&](const std::string& uri) -> std::string {
    try {
      ResolveResourceUri(uri, "/robots", options);
    } catch (const UrdfError& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_THAT(error("package://pr2_description/meshes/base.dae"),
              AllOf(HasSubstr("unknown package 'pr2_description'"),
                    HasSubstr("only package://uamp/ is known"), HasSubstr("/data/uamp")));
  EXPECT_THAT(error("package://uamp/../../etc/passwd"), HasSubstr("escapes the package root"));
  EXPECT_THAT(error("package://uamp/"), HasSubstr("names no file"));
  EXPECT_THAT(error("package:///x"), HasSubstr("names no package"));
  EXPECT_THAT(error("file://relative/path"), HasSubstr("must name an absolute path"));
  EXPECT_THAT(error("file:///bad%zz"), HasSubstr("malformed percent-escape"));
  EXPECT_THAT(error("http://example.com/m.obj"), HasSubstr("unsupported URI scheme 'http'"));
  EXPECT_THAT(error(""), HasSubstr("empty URI"));
}

TEST(UrdfResources, PackageRootFromEnvironmentThenCompileTimeDefault) {
  const char* saved = std::getenv("UAMP_DATA_DIR");
  const std::string saved_value = saved ? saved : "";
  ::setenv("UAMP_DATA_DIR", "/from/env", 1);
  EXPECT_EQ(PackageRoot(), "/from/env");
  EXPECT_EQ(ResolveResourceUri("package://uamp/x.obj", "/"), "/from/env/x.obj");
  UrdfImportOptions options;
  options.package_root = "/from/options";
  EXPECT_EQ(PackageRoot(options), "/from/options");
  ::unsetenv("UAMP_DATA_DIR");
  EXPECT_EQ(PackageRoot(), UAMP_EXPECTED_DATA_DIR);
  if (saved) ::setenv("UAMP_DATA_DIR", saved_value.c_str(), 1);
}

TEST(UrdfResources, MeshesLoadThroughPackageFileAndRelativePaths) {
  TempDir dir;
  WriteFile(dir / "pkg/meshes/a.obj", ObjCube("a", {0, 0, 0}, 1));
  WriteFile(dir / "abs/b.obj", ObjCube("b", {5, 0, 0}, 1));
  WriteFile(dir / "robot/meshes/c.obj", ObjCube("c", {0, 7, 0}, 1));
  const std::string xml = Robot(
      "<link name=\"l\">\n"
      "<visual><geometry><mesh filename=\"package://uamp/meshes/a.obj\"/></geometry></visual>\n"
      "<visual><geometry><mesh filename=\"file://" +
      (dir / "abs/b.obj") +
      "\"/></geometry></visual>\n"
      "<visual><geometry><mesh filename=\"meshes/c.obj\"/></geometry></visual>\n"
      "</link>\n");
  WriteFile(dir / "robot/r.urdf", xml);
  UrdfImportOptions options;
  options.package_root = dir / "pkg";
  const UrdfImport import = LoadUrdfFile(dir / "robot/r.urdf", options);
  EXPECT_TRUE(import.warnings.empty()) << ::testing::PrintToString(import.warnings);
  const Link& l = import.model->link(0);
  ASSERT_EQ(l.visuals.size(), 3u);
  EXPECT_EQ(l.visuals[0].geometry.mesh_file, dir / "pkg/meshes/a.obj");
  EXPECT_EQ(l.visuals[1].geometry.mesh_file, dir / "abs/b.obj");
  EXPECT_EQ(l.visuals[2].geometry.mesh_file, dir / "robot/meshes/c.obj");
  for (const Shape& s : l.visuals) {
    ASSERT_NE(s.geometry.mesh, nullptr) << s.geometry.mesh_file;
    EXPECT_EQ(s.geometry.mesh->vertices.size(), 8u);
    EXPECT_EQ(s.geometry.mesh->triangles.size(), 12u);
    ASSERT_EQ(s.geometry.convex_pieces.size(), 1u);
  }
  EXPECT_TRUE(
      test::MatricesNear(l.visuals[1].geometry.mesh->vertices[0], Eigen::Vector3d(5, 0, 0), 0.0));

  // An unknown package is a warning naming the link (an error when strict).
  const std::string other = Robot(
      "<link name=\"l\"><visual><geometry><mesh filename=\"package://other/m.obj\"/></geometry>"
      "</visual></link>\n");
  const UrdfImport warned = LoadUrdfString(other, dir.path().string(), options, "other.urdf");
  ASSERT_EQ(warned.warnings.size(), 1u);
  EXPECT_THAT(warned.warnings[0], AllOf(HasSubstr("link 'l'"), HasSubstr("package://other/m.obj"),
                                        HasSubstr("only package://uamp/ is known")));
  options.strict = true;
  EXPECT_THAT(ErrorOf(other, options).what, HasSubstr("unknown package 'other'"));
}

// ---------------------------------------------------------------------------------------------
// Model contents.

TEST(UrdfModel, InertialRotationIsApplied) {
  // I = diag(1, 2, 3) in the inertial frame, rotated by yaw π/4 into the link:
  //   R diag(a, b, c) Rᵀ = [[(a+b)/2, (a-b)/2, 0], [(a-b)/2, (a+b)/2, 0], [0, 0, c]].
  const std::string xml = Robot(
      "<link name=\"a\"><inertial><origin xyz=\"0.1 -0.2 0.3\" rpy=\"0 0 0.7853981633974483\"/>"
      "<mass value=\"2.5\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"2\" iyz=\"0\" izz=\"3\"/>"
      "</inertial></link>\n"
      "<link name=\"b\"><inertial><origin rpy=\"1.5707963267948966 0 0\"/>"
      "<mass value=\"0\"/><inertia ixx=\"1\" ixy=\"0.1\" ixz=\"0\" iyy=\"2\" iyz=\"0\" izz=\"3\"/>"
      "</inertial></link>\n"
      "<joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>\n");
  const UrdfImport import = LoadUrdfString(xml, "/");
  const Inertial& a = import.model->link(0).inertial;
  EXPECT_EQ(a.mass, 2.5);
  EXPECT_TRUE(test::MatricesNear(a.p_LCm, Eigen::Vector3d(0.1, -0.2, 0.3), 0.0));
  Eigen::Matrix3d expected;
  expected << 1.5, -0.5, 0, -0.5, 1.5, 0, 0, 0, 3;
  EXPECT_TRUE(test::MatricesNear(a.I_Cm_L, expected, 1e-15));
  // Roll π/2 maps inertial y to link z and z to -y: I_L = [[1, 0, 0.1], [0, 3, 0], [0.1, 0, 2]].
  const Inertial& b = import.model->link(1).inertial;
  EXPECT_EQ(b.mass, 0.0);
  expected << 1, 0, 0.1, 0, 3, 0, 0.1, 0, 2;
  EXPECT_TRUE(test::MatricesNear(b.I_Cm_L, expected, 1e-15));
  EXPECT_DOUBLE_EQ(import.model->TotalMass(), 2.5);
}

TEST(UrdfModel, ImpossibleInertiaIsAWarning) {
  const auto link = [](const std::string& name, const std::string& moments) {
    return "<link name=\"" + name + "\"><inertial><mass value=\"1\"/><inertia " + moments +
           "/></inertial></link>\n";
  };
  const std::string xml = Robot(
      link("ok", "ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"2\"") +
      link("negative", "ixx=\"-1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"") +
      link("triangle", "ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"3\"") +
      "<joint name=\"a\" type=\"fixed\"><parent link=\"ok\"/><child link=\"negative\"/></joint>\n"
      "<joint name=\"b\" type=\"fixed\"><parent link=\"ok\"/><child link=\"triangle\"/></joint>\n");
  const UrdfImport import = LoadUrdfString(xml, "/", {}, "i.urdf");
  ASSERT_EQ(import.warnings.size(), 2u) << ::testing::PrintToString(import.warnings);
  EXPECT_THAT(import.warnings[0],
              AllOf(HasSubstr("i.urdf:4: link 'negative'"), HasSubstr("a negative moment")));
  EXPECT_THAT(import.warnings[1], AllOf(HasSubstr("i.urdf:5: link 'triangle'"),
                                        HasSubstr("sum to less than the largest")));
}

TEST(UrdfModel, PrimitivesJointsDynamicsMimicAndExtensions) {
  const std::string xml = Robot(
      "<uamp end_effector=\"tip\" gripper_joint=\"slide\" arm_joints=\"elbow  wrist\"/>\n"
      "<link name=\"base\">\n"
      "  <visual name=\"body\"><origin xyz=\"1 2 3\" rpy=\"0 0 1.5707963267948966\"/>"
      "<geometry><box size=\"0.1 0.2 0.3\"/></geometry></visual>\n"
      "  <collision name=\"c\"><geometry><cylinder radius=\"0.05\" length=\"0.4\"/></geometry>"
      "</collision>\n"
      "  <collision><geometry><sphere radius=\"0.07\"/></geometry></collision>\n"
      "</link>\n"
      "<link name=\"upper\"/><link name=\"fore\"/><link name=\"tip\"/><link name=\"finger\"/>\n"
      "<joint name=\"elbow\" type=\"revolute\"><parent link=\"base\"/><child link=\"upper\"/>"
      "<origin xyz=\"0 0 0.5\"/><axis xyz=\"0 2 0\"/>"
      "<limit lower=\"-1\" upper=\"2\" effort=\"30\" velocity=\"3\"/>"
      "<dynamics damping=\"0.7\" friction=\"0.2\"/><uamp passive=\"true\"/></joint>\n"
      "<joint name=\"wrist\" type=\"continuous\"><parent link=\"upper\"/><child link=\"fore\"/>"
      "<dynamics damping=\"0.1\"/></joint>\n"
      "<joint name=\"slide\" type=\"prismatic\"><parent link=\"fore\"/><child link=\"tip\"/>"
      "<axis xyz=\"0 0 1\"/><limit lower=\"0.002\" upper=\"0.0175\" effort=\"5\" velocity=\"0.1\"/>"
      "<uamp passive=\"false\"/></joint>\n"
      "<joint name=\"mirror\" type=\"prismatic\"><parent link=\"fore\"/><child link=\"finger\"/>"
      "<limit lower=\"-0.0175\" upper=\"-0.002\" effort=\"5\" velocity=\"0.1\"/>"
      "<mimic joint=\"slide\" multiplier=\"-1\" offset=\"0.001\"/></joint>\n");
  const UrdfImport import = LoadUrdfString(xml, "/");
  EXPECT_TRUE(import.warnings.empty()) << ::testing::PrintToString(import.warnings);
  const Model& model = *import.model;

  const Link& base = LinkNamed(model, "base");
  ASSERT_EQ(base.visuals.size(), 1u);
  ASSERT_EQ(base.collisions.size(), 2u);
  EXPECT_EQ(base.visuals[0].name, "body");
  EXPECT_EQ(base.visuals[0].geometry.type, GeometryType::kBox);
  EXPECT_TRUE(
      test::MatricesNear(base.visuals[0].geometry.box_size, Eigen::Vector3d(0.1, 0.2, 0.3), 0.0));
  EXPECT_TRUE(test::MatricesNear(base.visuals[0].X_LG.translation(), Eigen::Vector3d(1, 2, 3), 0));
  EXPECT_TRUE(
      test::MatricesNear(base.visuals[0].X_LG.linear(), RotationFromRpy({0, 0, M_PI / 2}), 1e-15));
  EXPECT_EQ(base.collisions[0].geometry.type, GeometryType::kCylinder);
  EXPECT_EQ(base.collisions[0].geometry.radius, 0.05);
  EXPECT_EQ(base.collisions[0].geometry.length, 0.4);
  EXPECT_EQ(base.collisions[1].geometry.type, GeometryType::kSphere);
  EXPECT_EQ(base.collisions[1].geometry.radius, 0.07);

  const Joint& elbow = JointNamed(model, "elbow");
  EXPECT_EQ(elbow.type, JointType::kRevolute);
  EXPECT_TRUE(test::MatricesNear(elbow.axis_J, Eigen::Vector3d(0, 1, 0), 0.0));  // Normalised.
  EXPECT_TRUE(test::MatricesNear(elbow.X_PJ.translation(), Eigen::Vector3d(0, 0, 0.5), 0.0));
  EXPECT_EQ(elbow.limits.lower, -1.0);
  EXPECT_EQ(elbow.limits.upper, 2.0);
  EXPECT_EQ(elbow.limits.effort, 30.0);
  EXPECT_EQ(elbow.limits.velocity, 3.0);
  EXPECT_EQ(elbow.damping, 0.7);
  EXPECT_EQ(elbow.friction, 0.2);
  EXPECT_TRUE(elbow.passive);
  const Joint& wrist = JointNamed(model, "wrist");
  EXPECT_EQ(wrist.type, JointType::kContinuous);
  EXPECT_TRUE(test::MatricesNear(wrist.axis_J, Eigen::Vector3d(1, 0, 0), 0.0));  // URDF default.
  EXPECT_EQ(wrist.damping, 0.1);
  EXPECT_EQ(wrist.friction, 0.0);
  EXPECT_FALSE(wrist.passive);
  EXPECT_FALSE(JointNamed(model, "slide").passive);

  const Joint& mirror = JointNamed(model, "mirror");
  ASSERT_TRUE(mirror.mimic.has_value());
  EXPECT_EQ(mirror.mimic->source_joint, *model.FindJoint("slide"));
  EXPECT_EQ(mirror.mimic->multiplier, -1.0);
  EXPECT_EQ(mirror.mimic->offset, 0.001);
  EXPECT_EQ(mirror.q_index, -1);
  EXPECT_EQ(model.num_positions(), 3);  // elbow, wrist, slide; the mimic joint follows slide.

  EXPECT_EQ(import.robot.end_effector, "tip");
  EXPECT_EQ(import.robot.gripper_joint, "slide");
  EXPECT_EQ(import.robot.arm_joints, (std::vector<std::string>{"elbow", "wrist"}));
}

TEST(UrdfModel, RobotDeclarationIsEmptyWhenAbsentAndValidated) {
  const std::string body =
      "<link name=\"a\"/><link name=\"b\"/>\n"
      "<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/>"
      "<limit lower=\"0\" upper=\"1\"/></joint>\n"
      "<joint name=\"f\" type=\"fixed\"><parent link=\"b\"/><child link=\"c\"/></joint>\n"
      "<link name=\"c\"/>\n";
  const UrdfImport plain = LoadUrdfString(Robot(body), "/");
  EXPECT_TRUE(plain.robot.end_effector.empty());
  EXPECT_TRUE(plain.robot.gripper_joint.empty());
  EXPECT_TRUE(plain.robot.arm_joints.empty());

  EXPECT_THAT(ErrorOf(Robot("<uamp end_effector=\"ghost\"/>\n" + body)).what,
              HasSubstr("robot: <uamp> end_effector names link 'ghost', which does not exist"));
  EXPECT_THAT(ErrorOf(Robot("<uamp gripper_joint=\"nope\"/>\n" + body)).what,
              HasSubstr("<uamp> gripper_joint names joint 'nope', which does not exist"));
  EXPECT_THAT(ErrorOf(Robot("<uamp arm_joints=\"j f\"/>\n" + body)).what,
              HasSubstr("<uamp> arm_joints names joint 'f', which is fixed"));
  EXPECT_THAT(ErrorOf(Robot("<uamp arm_joints=\"j j\"/>\n" + body)).what,
              HasSubstr("<uamp> arm_joints names joint 'j' twice"));
  EXPECT_THAT(ErrorOf(Robot("<uamp/><uamp/>\n" + body)).what,
              HasSubstr("more than one robot-level <uamp> element"));
  const std::string bad_passive = Robot(
      "<link name=\"a\"/><link name=\"b\"/>\n<joint name=\"j\" type=\"continuous\"><parent "
      "link=\"a\"/><child link=\"b\"/><uamp passive=\"yes\"/></joint>\n");
  EXPECT_THAT(ErrorOf(bad_passive).what,
              HasSubstr("joint 'j': <uamp> passive must be 'true' or 'false', got 'yes'"));
  const UrdfImport unknown = LoadUrdfString(Robot("<uamp colour=\"red\"/>\n" + body), "/");
  ASSERT_EQ(unknown.warnings.size(), 1u);
  EXPECT_THAT(unknown.warnings[0], HasSubstr("<uamp> attribute 'colour' is not known"));
}

// ---------------------------------------------------------------------------------------------
// Meshes.

TEST(Mesh, ObjPiecesScaleAndHulls) {
  TempDir dir;
  WriteFile(dir / "two.obj", ObjCube("first", {0, 0, 0}, 1) + ObjCube("second", {3, 0, 0}, 9));
  const Eigen::Vector3d scale(2, 3, 4);
  const std::shared_ptr<const MeshAsset> mesh = LoadMesh(dir / "two.obj", scale);
  ASSERT_EQ(mesh->pieces.size(), 2u);
  EXPECT_EQ(mesh->mesh->vertices.size(), 16u);
  EXPECT_EQ(mesh->mesh->triangles.size(), 24u);
  ASSERT_EQ(mesh->convex_pieces.size(), 2u);
  Eigen::Vector3d lo = mesh->mesh->vertices[0], hi = lo;
  for (const Eigen::Vector3d& v : mesh->mesh->vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  EXPECT_TRUE(test::MatricesNear(lo, Eigen::Vector3d(0, 0, 0), 0.0));
  EXPECT_TRUE(test::MatricesNear(hi, Eigen::Vector3d(8, 3, 4), 0.0));  // (4, 1, 1) ⊙ scale.
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_TRUE(IsConvexHullOf(*mesh->convex_pieces[i], mesh->pieces[i]->vertices));
    EXPECT_EQ(mesh->convex_pieces[i]->vertices.size(), 8u);
    EXPECT_EQ(mesh->convex_pieces[i]->triangles.size(), 12u);
  }
}

TEST(Mesh, StlAndColladaLoadInTheGeometryFrame) {
  TempDir dir;
  // A tetrahedron in ASCII STL.
  WriteFile(dir / "tet.stl",
            "solid t\n"
            "facet normal 0 0 -1\n outer loop\n  vertex 0 0 0\n  vertex 0 1 0\n  vertex 1 0 0\n"
            " endloop\nendfacet\n"
            "facet normal 0 -1 0\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  vertex 0 0 1\n"
            " endloop\nendfacet\n"
            "facet normal -1 0 0\n outer loop\n  vertex 0 0 0\n  vertex 0 0 1\n  vertex 0 1 0\n"
            " endloop\nendfacet\n"
            "facet normal 1 1 1\n outer loop\n  vertex 1 0 0\n  vertex 0 1 0\n  vertex 0 0 1\n"
            " endloop\nendfacet\nendsolid t\n");
  const std::shared_ptr<const MeshAsset> stl = LoadMesh(dir / "tet.stl", {0.5, 0.5, 0.5});
  EXPECT_EQ(stl->mesh->vertices.size(), 4u);
  EXPECT_EQ(stl->mesh->triangles.size(), 4u);
  ASSERT_EQ(stl->convex_pieces.size(), 1u);
  EXPECT_TRUE(IsConvexHullOf(*stl->convex_pieces[0], stl->pieces[0]->vertices));
  for (const Eigen::Vector3d& v : stl->mesh->vertices) EXPECT_LE(v.sum(), 0.5 + 1e-15);

  // A COLLADA file declaring Y_UP with a node translation: the translation applies, the up-axis
  // conversion does not (ROS convention).
  WriteFile(dir / "tet.dae", R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="meter" meter="1"/><up_axis>Y_UP</up_axis></asset>
  <library_geometries>
    <geometry id="tet" name="tet"><mesh>
      <source id="tet-pos">
        <float_array id="tet-pos-array" count="12">0 0 0 1 0 0 0 1 0 0 0 1</float_array>
        <technique_common><accessor source="#tet-pos-array" count="4" stride="3">
          <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
        </accessor></technique_common>
      </source>
      <vertices id="tet-vtx"><input semantic="POSITION" source="#tet-pos"/></vertices>
      <triangles count="4"><input semantic="VERTEX" source="#tet-vtx" offset="0"/>
        <p>0 2 1 0 1 3 0 3 2 1 2 3</p></triangles>
    </mesh></geometry>
  </library_geometries>
  <library_visual_scenes>
    <visual_scene id="Scene" name="Scene">
      <node id="n" name="n"><matrix>1 0 0 10 0 1 0 20 0 0 1 30 0 0 0 1</matrix>
        <instance_geometry url="#tet"/></node>
    </visual_scene>
  </library_visual_scenes>
  <scene><instance_visual_scene url="#Scene"/></scene>
</COLLADA>
)");
  const std::shared_ptr<const MeshAsset> dae = LoadMesh(dir / "tet.dae", {1, 1, 2});
  ASSERT_EQ(dae->mesh->vertices.size(), 4u);
  std::set<std::array<double, 3>> vertices;
  for (const Eigen::Vector3d& v : dae->mesh->vertices) vertices.insert({v.x(), v.y(), v.z()});
  const std::set<std::array<double, 3>> expected{
      {10, 20, 60}, {11, 20, 60}, {10, 21, 60}, {10, 20, 62}};
  EXPECT_EQ(vertices, expected);
  ASSERT_EQ(dae->convex_pieces.size(), 1u);
}

TEST(Mesh, MissingAndUnreadableFilesAreWarningsNamingFileAndLink) {
  TempDir dir;
  WriteFile(dir / "garbage.stl", std::string("\x01\x02not a mesh at all\xff", 21));
  WriteFile(dir / "empty.obj", "# nothing here\n");
  const std::string xml = Robot(
      "<link name=\"body\">\n"
      "<visual><geometry><mesh filename=\"garbage.stl\"/></geometry></visual>\n"
      "<collision><geometry><mesh filename=\"garbage.stl\"/></geometry></collision>\n"
      "<collision><geometry><mesh filename=\"empty.obj\"/></geometry></collision>\n"
      "<collision><geometry><mesh filename=\"gone.obj\"/></geometry></collision>\n"
      "</link>\n");
  const UrdfImport import = LoadUrdfString(xml, dir.path().string(), {}, "m.urdf");
  ASSERT_EQ(import.warnings.size(), 3u) << ::testing::PrintToString(import.warnings);
  EXPECT_THAT(import.warnings[0],
              AllOf(HasSubstr("m.urdf:4: link 'body'"), HasSubstr(dir / "garbage.stl")));
  EXPECT_THAT(import.warnings[1], AllOf(HasSubstr("link 'body'"), HasSubstr(dir / "empty.obj")));
  EXPECT_THAT(import.warnings[2], AllOf(HasSubstr("link 'body'"), HasSubstr(dir / "gone.obj"),
                                        HasSubstr("does not exist")));
  for (const Shape& s : import.model->link(0).collisions) EXPECT_EQ(s.geometry.mesh, nullptr);

  UrdfImportOptions strict;
  strict.strict = true;
  const CaughtError e = ErrorOf(Robot("<link name=\"body\"><visual><geometry><mesh filename=\"" +
                                      (dir / "garbage.stl") + "\"/></geometry></visual></link>"),
                                strict);
  EXPECT_EQ(e.element, "link 'body'");
  EXPECT_THAT(e.what, AllOf(HasSubstr("cannot read mesh file"), HasSubstr("garbage.stl")));
}

TEST(Mesh, ConvexHullPropertiesOnRandomClouds) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 4 + trial % 97;
    const double scale = std::pow(10.0, std::uniform_int_distribution<int>(-3, 3)(rng));
    const Eigen::Vector3d centre(u(rng) * 100, u(rng) * 100, u(rng) * 100);
    std::vector<Eigen::Vector3d> points;
    for (int i = 0; i < n; ++i) {
      Eigen::Vector3d p(u(rng), u(rng), u(rng));
      if (trial % 3 == 1) p.normalize();         // Every point on a sphere: all are hull vertices.
      if (trial % 3 == 2) p = p.array().sign();  // Cube corners, repeated: coplanar faces.
      points.push_back(centre + scale * p);
    }
    const std::shared_ptr<const TriangleMesh> hull = ConvexHull(points);
    if (trial % 3 == 2 && n >= 40) {
      ASSERT_NE(hull, nullptr) << "trial " << trial;  // 40 sign samples hit all 8 corners w.h.p.
    }
    if (!hull) continue;
    ASSERT_TRUE(IsConvexHullOf(*hull, points)) << "trial " << trial << " n " << n;
  }
}

TEST(Mesh, DegeneratePointSetsHaveNoHull) {
  EXPECT_EQ(ConvexHull({}), nullptr);
  EXPECT_EQ(ConvexHull({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}), nullptr);
  std::vector<Eigen::Vector3d> flat;
  for (int i = 0; i < 50; ++i) flat.emplace_back(std::cos(i), std::sin(i), 0.25);
  EXPECT_EQ(ConvexHull(flat), nullptr);
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < 10; ++i) line.emplace_back(i, 2 * i, 3 * i);
  EXPECT_EQ(ConvexHull(line), nullptr);
  EXPECT_EQ(ConvexHull(std::vector<Eigen::Vector3d>(10, Eigen::Vector3d(1, 2, 3))), nullptr);
  std::vector<Eigen::Vector3d> with_nan{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  with_nan.emplace_back(std::nan(""), 0, 0);
  EXPECT_EQ(ConvexHull(with_nan), nullptr);
  EXPECT_THROW(LoadMesh("/x.obj", {1, 0, 1}), std::invalid_argument);
}

TEST(MeshFuzz, CorruptedFilesLoadOrThrowMeshError) {
  TempDir dir;
  // Valid starting points in four formats (binary STL: 80-byte header, count, 50 bytes a facet).
  std::string binary_stl(80, ' ');
  const auto put = [&](auto value) {
    binary_stl.append(reinterpret_cast<const char*>(&value), sizeof(value));
  };
  put(std::uint32_t{4});
  const float tet[4][3][3] = {{{0, 0, 0}, {0, 1, 0}, {1, 0, 0}},
                              {{0, 0, 0}, {1, 0, 0}, {0, 0, 1}},
                              {{0, 0, 0}, {0, 0, 1}, {0, 1, 0}},
                              {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
  for (const auto& facet : tet) {
    for (int k = 0; k < 3; ++k) put(0.0f);
    for (const auto& v : facet) {
      for (float x : v) put(x);
    }
    put(std::uint16_t{0});
  }
  const std::vector<std::pair<std::string, std::string>> seeds{
      {"obj", ObjCube("a", {0, 0, 0}, 1) + ObjCube("b", {2, 0, 0}, 9)},
      {"stl",
       "solid t\nfacet normal 0 0 -1\n outer loop\n  vertex 0 0 0\n  vertex 0 1 0\n  vertex 1 0 "
       "0\n endloop\nendfacet\nfacet normal 1 1 1\n outer loop\n  vertex 1 0 0\n  vertex 0 1 "
       "0\n  vertex 0 0 1\n endloop\nendfacet\nendsolid t\n"},
      {"stl", binary_stl},
      {"dae",
       "<?xml version=\"1.0\"?><COLLADA xmlns=\"http://www.collada.org/2005/11/COLLADASchema\" "
       "version=\"1.4.1\"><library_geometries><geometry id=\"g\"><mesh><source id=\"p\">"
       "<float_array id=\"pa\" count=\"12\">0 0 0 1 0 0 0 1 0 0 0 1</float_array>"
       "<technique_common><accessor source=\"#pa\" count=\"4\" stride=\"3\"><param name=\"X\" "
       "type=\"float\"/><param name=\"Y\" type=\"float\"/><param name=\"Z\" type=\"float\"/>"
       "</accessor></technique_common></source><vertices id=\"v\"><input semantic=\"POSITION\" "
       "source=\"#p\"/></vertices><triangles count=\"4\"><input semantic=\"VERTEX\" "
       "source=\"#v\" offset=\"0\"/><p>0 2 1 0 1 3 0 3 2 1 2 3</p></triangles></mesh></geometry>"
       "</library_geometries><library_visual_scenes><visual_scene id=\"s\"><node id=\"n\">"
       "<instance_geometry url=\"#g\"/></node></visual_scene></library_visual_scenes><scene>"
       "<instance_visual_scene url=\"#s\"/></scene></COLLADA>"}};
  for (const auto& [extension, text] : seeds) {
    const std::string path = dir / ("seed." + extension);
    WriteFile(path, text);
    ASSERT_NO_THROW(LoadMesh(path, {1, 1, 1}, false)) << path;
  }
  const std::vector<std::string> nasty{"nan",      "-inf", "1e999", "-",
                                       "99999999", "#",    "\n",    "f 1 2 999"};
  std::mt19937 rng(5);
  int loaded = 0;
  int rejected = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const auto& [extension, seed] = seeds[trial % seeds.size()];
    std::string bytes = seed;
    for (int m = 0; m < 1 + trial % 4; ++m) {
      std::uniform_int_distribution<std::size_t> at(0, bytes.size() - 1);
      switch (std::uniform_int_distribution<int>(0, 3)(rng)) {
        case 0:
          bytes[at(rng)] = static_cast<char>(std::uniform_int_distribution<int>(0, 255)(rng));
          break;
        case 1:
          bytes.resize(at(rng));
          break;
        case 2:
          bytes.insert(at(rng),
                       nasty[std::uniform_int_distribution<std::size_t>(0, nasty.size() - 1)(rng)]);
          break;
        default:
          bytes.erase(at(rng), std::uniform_int_distribution<std::size_t>(1, 20)(rng));
          break;
      }
      if (bytes.empty()) bytes = " ";
    }
    const std::string path = dir / ("fuzz." + extension);
    WriteFile(path, bytes);
    try {
      const std::shared_ptr<const MeshAsset> mesh = LoadMesh(path, {1, 2, 3}, false);
      for (const Eigen::Vector3d& v : mesh->mesh->vertices) ASSERT_TRUE(v.allFinite());
      for (const Eigen::Vector3i& t : mesh->mesh->triangles) {
        ASSERT_TRUE(t.minCoeff() >= 0 &&
                    t.maxCoeff() < static_cast<int>(mesh->mesh->vertices.size()));
      }
      for (std::size_t i = 0; i < mesh->convex_pieces.size(); ++i) {
        ASSERT_TRUE(IsConvexHullOf(*mesh->convex_pieces[i],
                                   mesh->pieces[mesh->convex_piece_source[i]]->vertices))
            << "trial " << trial;
      }
      ++loaded;
    } catch (const MeshError& e) {
      ASSERT_THAT(e.what(), HasSubstr(path));
      ++rejected;
    } catch (const std::exception& e) {
      FAIL() << "trial " << trial << ": not a MeshError: " << e.what();
    }
  }
  EXPECT_GT(loaded, 20);
  EXPECT_GT(rejected, 20);
}

// ---------------------------------------------------------------------------------------------
// The mesh cache.

TEST(MeshCache, LoadingAModelTwiceSharesTheMeshes) {
  ClearMeshCache();
  const UrdfImport first = LoadUrdfFile(PartNet("cabinet_48479"));
  const MeshCacheStats after_first = GetMeshCacheStats();
  EXPECT_EQ(after_first.entries, 17u);  // 17 distinct OBJ files.
  const UrdfImport second = LoadUrdfFile(PartNet("cabinet_48479"));
  const MeshCacheStats after_second = GetMeshCacheStats();
  EXPECT_EQ(after_second.misses, after_first.misses);  // No file was read again.
  EXPECT_EQ(after_second.entries, 17u);
  EXPECT_GT(after_second.hits, after_first.hits);
  for (int l = 0; l < first.model->num_links(); ++l) {
    const Link& a = first.model->link(l);
    const Link& b = second.model->link(l);
    for (std::size_t s = 0; s < a.collisions.size(); ++s) {
      EXPECT_EQ(a.collisions[s].geometry.mesh, b.collisions[s].geometry.mesh);
      ASSERT_NE(a.collisions[s].geometry.mesh, nullptr);
      EXPECT_EQ(a.collisions[s].geometry.convex_pieces, b.collisions[s].geometry.convex_pieces);
    }
  }
  // Another scale is another entry.
  const std::string file = first.model->link(1).collisions[0].geometry.mesh_file;
  EXPECT_NE(LoadMesh(file, {2, 2, 2}), LoadMesh(file));
  EXPECT_EQ(LoadMesh(file, {2, 2, 2}), LoadMesh(file, {2, 2, 2}));
  // Without the cache, or after clearing it, the file is read again.
  EXPECT_NE(LoadMesh(file, {1, 1, 1}, false), LoadMesh(file));
  const std::shared_ptr<const MeshAsset> before_clear = LoadMesh(file);
  ClearMeshCache();
  EXPECT_EQ(GetMeshCacheStats().entries, 0u);
  EXPECT_NE(LoadMesh(file), before_clear);
}

TEST(MeshCache, AChangedFileIsReadAgain) {
  TempDir dir;
  const std::string file = dir / "m.obj";
  WriteFile(file, ObjCube("a", {0, 0, 0}, 1));
  const std::shared_ptr<const MeshAsset> original = LoadMesh(file);
  EXPECT_EQ(LoadMesh(file), original);
  WriteFile(file, ObjCube("a", {0, 0, 0}, 1) + ObjCube("b", {2, 0, 0}, 9));
  // Make sure the modification time differs even on coarse-grained file systems.
  fs::last_write_time(file, fs::last_write_time(file) + std::chrono::seconds(2));
  const std::shared_ptr<const MeshAsset> changed = LoadMesh(file);
  EXPECT_NE(changed, original);
  EXPECT_EQ(changed->pieces.size(), 2u);
}

TEST(MeshCache, ConcurrentLoadsShareOneMeshPerFile) {
  ClearMeshCache();
  const UrdfImport reference = LoadUrdfFile(PartNet("door_8966"));
  std::atomic<int> mismatches{0};
  std::atomic<int> failures{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&] {
      for (int i = 0; i < 3; ++i) {
        try {
          const UrdfImport import = LoadUrdfFile(PartNet("door_8966"));
          const Link& a = import.model->link(2);
          const Link& b = reference.model->link(2);
          for (std::size_t s = 0; s < a.visuals.size(); ++s) {
            if (a.visuals[s].geometry.mesh != b.visuals[s].geometry.mesh) ++mismatches;
          }
          if (import.warnings.size() != 2) ++failures;
        } catch (...) {
          ++failures;
        }
      }
    });
  }
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(mismatches.load(), 0);
  EXPECT_EQ(failures.load(), 0);
}

// ---------------------------------------------------------------------------------------------
// Bad input never crashes.

TEST(UrdfFuzz, MutatedDocumentsLoadOrThrowUrdfError) {
  const std::string valid = Robot(
      "<link name=\"base\"><inertial><origin xyz=\"0 0 0.1\" rpy=\"0.1 0.2 0.3\"/>"
      "<mass value=\"1.2\"/><inertia ixx=\"0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.2\" iyz=\"0\" "
      "izz=\"0.3\"/></inertial>\n"
      "<visual><origin xyz=\"0 0 0\"/><geometry><box size=\"1 2 3\"/></geometry></visual>\n"
      "<collision><geometry><cylinder radius=\"0.1\" length=\"0.2\"/></geometry></collision>\n"
      "<collision><geometry><sphere radius=\"0.3\"/></geometry></collision>\n"
      "<collision><geometry><mesh filename=\"package://uamp/none.obj\" scale=\"1 1 1\"/>"
      "</geometry></collision></link>\n"
      "<link name=\"a\"/><link name=\"b\"/><link name=\"c\"/>\n"
      "<joint name=\"j1\" type=\"revolute\"><parent link=\"base\"/><child link=\"a\"/>"
      "<origin xyz=\"0 0 1\" rpy=\"0 0 0\"/><axis xyz=\"0 0 1\"/>"
      "<limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>"
      "<dynamics damping=\"0.1\" friction=\"0\"/><uamp passive=\"true\"/></joint>\n"
      "<joint name=\"j2\" type=\"prismatic\"><parent link=\"a\"/><child link=\"b\"/>"
      "<axis xyz=\"1 0 0\"/><limit lower=\"0\" upper=\"1\"/></joint>\n"
      "<joint name=\"j3\" type=\"continuous\"><parent link=\"b\"/><child link=\"c\"/>"
      "<mimic joint=\"j1\" multiplier=\"2\" offset=\"0\"/></joint>\n"
      "<uamp end_effector=\"c\" gripper_joint=\"j2\" arm_joints=\"j1 j2\"/>\n");
  ASSERT_NO_THROW(LoadUrdfString(valid, "/"));
  const std::vector<std::string> nasty{
      "nan",  "inf", "-1",    "0",      "",      "1 2", "abc", "1e400", "-0",
      "base", "j1",  "fixed", "planar", "0 0 0", "\"",  "<",   "&amp;", std::string(300, '9')};
  std::mt19937 rng(99);
  int loaded = 0;
  int rejected = 0;
  for (int trial = 0; trial < 1500; ++trial) {
    std::string xml = valid;
    const int mutations = 1 + trial % 3;
    for (int m = 0; m < mutations; ++m) {
      const int kind = std::uniform_int_distribution<int>(0, 3)(rng);
      if (kind == 0) {
        // Replace one attribute value.
        std::vector<std::size_t> quotes;
        for (std::size_t i = xml.find("=\""); i != std::string::npos; i = xml.find("=\"", i + 1)) {
          quotes.push_back(i + 2);
        }
        const std::size_t begin =
            quotes[std::uniform_int_distribution<std::size_t>(0, quotes.size() - 1)(rng)];
        const std::size_t end = xml.find('"', begin);
        if (end == std::string::npos) continue;
        xml.replace(begin, end - begin,
                    nasty[std::uniform_int_distribution<std::size_t>(0, nasty.size() - 1)(rng)]);
      } else if (kind == 1) {
        // Delete a span.
        const std::size_t at = std::uniform_int_distribution<std::size_t>(0, xml.size() - 1)(rng);
        xml.erase(at, std::uniform_int_distribution<std::size_t>(1, 40)(rng));
      } else if (kind == 2) {
        // Duplicate a line.
        std::vector<std::size_t> starts{0};
        for (std::size_t i = 0; i + 1 < xml.size(); ++i) {
          if (xml[i] == '\n') starts.push_back(i + 1);
        }
        const std::size_t k = std::uniform_int_distribution<std::size_t>(0, starts.size() - 2)(rng);
        xml.insert(starts[k], xml.substr(starts[k], starts[k + 1] - starts[k]));
      } else {
        // Rename an element.
        const std::size_t at =
            xml.find('<', std::uniform_int_distribution<std::size_t>(0, xml.size() - 1)(rng));
        if (at != std::string::npos && at + 1 < xml.size() && xml[at + 1] != '/' &&
            xml[at + 1] != '?') {
          xml.insert(at + 1, "x");
        }
      }
    }
    try {
      const UrdfImport import = LoadUrdfString(xml, "/", {}, "fuzz.urdf");
      ASSERT_TRUE(import.model && import.model->finalized());
      for (const Joint& j : import.model->joints()) {
        ASSERT_TRUE(j.X_PJ.matrix().allFinite()) << xml;
        ASSERT_TRUE(j.axis_J.allFinite()) << xml;
      }
      for (const Link& l : import.model->links()) {
        ASSERT_TRUE(l.inertial.I_Cm_L.allFinite() && std::isfinite(l.inertial.mass)) << xml;
        for (const Shape& s : l.collisions) ASSERT_TRUE(s.X_LG.matrix().allFinite()) << xml;
      }
      ++loaded;
    } catch (const UrdfError& e) {
      ASSERT_THAT(e.what(), HasSubstr("fuzz.urdf")) << xml;
      ++rejected;
    } catch (const std::exception& e) {
      FAIL() << "not a UrdfError: " << e.what() << "\n" << xml;
    }
  }
  EXPECT_GT(loaded, 100);
  EXPECT_GT(rejected, 500);
}

}  // namespace
}  // namespace uamp::planner
