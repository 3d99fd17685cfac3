// URDF import: the XML check (urdf_check.cpp), urdfdom for the robot description, the mesh cache
// for geometry, then the Model.

#include "uamp/model_io/urdf.h"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "uamp/model_io/mesh.h"
#include "urdf_internal.h"

#ifndef UAMP_DEFAULT_DATA_DIR
#error "UAMP_DEFAULT_DATA_DIR must be defined by the build"
#endif

namespace uamp::planner {
namespace {

namespace fs = std::filesystem;
using internal::Quoted;

std::string Compose(const std::string& file, int line, const std::string& element,
                    const std::string& problem) {
  std::string s = file;
  if (!s.empty() && line > 0) s += ":" + std::to_string(line);
  if (!s.empty()) s += ": ";
  if (!element.empty()) s += element + ": ";
  return s + problem;
}

// ---------------------------------------------------------------------------------------------
// urdfdom, without its console output.

// Collects what urdfdom logs on this thread while it parses; passes other threads' messages on.
class CapturingHandler : public console_bridge::OutputHandler {
 public:
  explicit CapturingHandler(console_bridge::OutputHandler* previous)
      : previous_(previous), owner_(std::this_thread::get_id()) {}
  void log(const std::string& text, console_bridge::LogLevel level, const char* filename,
           int line) override {
    if (std::this_thread::get_id() != owner_) {
      if (previous_ != nullptr) previous_->log(text, level, filename, line);
      return;
    }
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) messages_.push_back(text);
  }
  const std::vector<std::string>& messages() const { return messages_; }

 private:
  console_bridge::OutputHandler* previous_;
  std::thread::id owner_;
  std::vector<std::string> messages_;
};

// console_bridge has one global handler: parse one document at a time.
std::mutex& UrdfdomMutex() {
  static std::mutex mutex;
  return mutex;
}

urdf::ModelInterfaceSharedPtr ParseWithUrdfdom(const std::string& xml,
                                               std::vector<std::string>* messages) {
  std::lock_guard<std::mutex> lock(UrdfdomMutex());
  CapturingHandler handler(console_bridge::getOutputHandler());
  console_bridge::useOutputHandler(&handler);
  struct Restore {
    ~Restore() { console_bridge::restorePreviousOutputHandler(); }
  } restore;
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    model.reset();
    *messages = handler.messages();
    messages->push_back(e.what());
    return model;
  }
  *messages = handler.messages();
  return model;
}

// ---------------------------------------------------------------------------------------------
// Conversions.

Eigen::Isometry3d ToIsometry(const urdf::Pose& pose) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  Eigen::Quaterniond q(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z);
  X.linear() = q.normalized().toRotationMatrix();
  return X;
}

Eigen::Vector3d ToVector(const urdf::Vector3& v) { return Eigen::Vector3d(v.x, v.y, v.z); }

Inertial ToInertial(const urdf::Inertial& in) {
  Inertial out;
  out.mass = in.mass;
  const Eigen::Isometry3d X_LI = ToIsometry(in.origin);
  out.p_LCm = X_LI.translation();
  Eigen::Matrix3d I_I;
  I_I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  const Eigen::Matrix3d R_LI = X_LI.linear();
  out.I_Cm_L = R_LI * I_I * R_LI.transpose();
  return out;
}

// Why an inertia matrix about the centre of mass is not physically possible, if it is not:
// principal moments must be non-negative and obey the triangle inequality (a + b >= c).
std::optional<std::string> InertiaProblem(const Eigen::Matrix3d& I) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(I, Eigen::EigenvaluesOnly);
  const Eigen::Vector3d& moments = solver.eigenvalues();  // Ascending.
  const double tolerance = 1e-9 * moments.cwiseAbs().maxCoeff();
  std::ostringstream s;
  s << "the inertia is not physically possible (principal moments " << moments[0] << ", "
    << moments[1] << ", " << moments[2] << " kg*m^2: ";
  if (moments[0] < -tolerance) {
    s << "a negative moment)";
    return s.str();
  }
  if (moments[0] + moments[1] < moments[2] - tolerance) {
    s << "the two smaller sum to less than the largest)";
    return s.str();
  }
  return std::nullopt;
}

// Mesh problems of one import, one per (link, file), turned into warnings or a strict error.
class MeshProblems {
 public:
  MeshProblems(const std::string& file, const UrdfImportOptions& options)
      : file_(file), options_(options) {}

  void Report(const std::string& link, int line, const std::string& mesh,
              const std::string& problem) {
    if (!reported_.insert({link, mesh}).second) return;
    const std::string text = problem + "; the link's shapes that use it have no mesh";
    if (options_.strict) throw UrdfError(file_, line, Quoted("link", link), problem);
    warnings_.push_back(Compose(file_, line, Quoted("link", link), text));
  }
  std::vector<std::string>& warnings() { return warnings_; }

 private:
  const std::string& file_;
  const UrdfImportOptions& options_;
  std::set<std::pair<std::string, std::string>> reported_;
  std::vector<std::string> warnings_;
};

Geometry ToGeometry(const urdf::Geometry& in, const std::string& link, int line,
                    const std::string& base_dir, const UrdfImportOptions& options,
                    MeshProblems* problems) {
  Geometry out;
  switch (in.type) {
    case urdf::Geometry::BOX: {
      out.type = GeometryType::kBox;
      out.box_size = ToVector(static_cast<const urdf::Box&>(in).dim);
      break;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& cylinder = static_cast<const urdf::Cylinder&>(in);
      out.type = GeometryType::kCylinder;
      out.radius = cylinder.radius;
      out.length = cylinder.length;
      break;
    }
    case urdf::Geometry::SPHERE: {
      out.type = GeometryType::kSphere;
      out.radius = static_cast<const urdf::Sphere&>(in).radius;
      break;
    }
    case urdf::Geometry::MESH: {
      const auto& mesh = static_cast<const urdf::Mesh&>(in);
      out.type = GeometryType::kMesh;
      out.mesh_scale = ToVector(mesh.scale);
      try {
        out.mesh_file = ResolveResourceUri(mesh.filename, base_dir, options);
      } catch (const UrdfError& e) {
        out.mesh_file = mesh.filename;
        problems->Report(link, line, mesh.filename, "mesh '" + mesh.filename + "': " + e.problem());
        break;
      }
      if (!options.load_meshes) break;
      try {
        std::shared_ptr<const MeshAsset> asset = LoadMesh(out.mesh_file, out.mesh_scale);
        out.mesh = asset->mesh;
        if (options.convex_pieces) out.convex_pieces = asset->convex_pieces;
      } catch (const MeshError& e) {
        problems->Report(link, line, out.mesh_file, e.what());
      } catch (const std::invalid_argument& e) {
        problems->Report(link, line, out.mesh_file, e.what());
      }
      break;
    }
  }
  return out;
}

JointType ToJointType(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE:
      return JointType::kRevolute;
    case urdf::Joint::CONTINUOUS:
      return JointType::kContinuous;
    case urdf::Joint::PRISMATIC:
      return JointType::kPrismatic;
    default:
      return JointType::kFixed;
  }
}

bool StartsWith(const std::string& s, const std::string& prefix) {
  return s.compare(0, prefix.size(), prefix) == 0;
}

// Decodes %XX escapes; nullopt on a malformed escape.
std::optional<std::string> PercentDecode(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '%') {
      out += s[i];
      continue;
    }
    if (i + 2 >= s.size() || !std::isxdigit(static_cast<unsigned char>(s[i + 1])) ||
        !std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
      return std::nullopt;
    }
    out += static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16));
    i += 2;
  }
  return out;
}

std::string Normalized(const fs::path& p) { return fs::absolute(p).lexically_normal().string(); }

}  // namespace

UrdfError::UrdfError(std::string file, int line, std::string element, const std::string& problem)
    : std::runtime_error(Compose(file, line, element, problem)),
      file_(std::move(file)),
      line_(line),
      element_(std::move(element)),
      problem_(problem) {}

std::string PackageRoot(const UrdfImportOptions& options) {
  if (!options.package_root.empty()) return options.package_root;
  const char* env = std::getenv("UAMP_DATA_DIR");
  if (env != nullptr && *env != '\0') return env;
  return UAMP_DEFAULT_DATA_DIR;
}

std::string ResolveResourceUri(const std::string& uri, const std::string& base_dir,
                               const UrdfImportOptions& options) {
  const auto fail = [&](const std::string& problem) -> UrdfError {
    return UrdfError("", 0, "", "resource '" + uri + "': " + problem);
  };
  if (uri.empty()) throw fail("empty URI");
  if (StartsWith(uri, "package://")) {
    const std::string rest = uri.substr(10);
    const std::size_t slash = rest.find('/');
    const std::string package = rest.substr(0, slash);
    if (package.empty()) throw fail("package:// URI names no package");
    const std::string root = PackageRoot(options);
    if (package != "uamp") {
      throw fail("unknown package '" + package +
                 "': only package://uamp/ is known (it resolves to '" + root + "')");
    }
    if (slash == std::string::npos || slash + 1 >= rest.size()) {
      throw fail("package:// URI names no file inside the package");
    }
    const fs::path root_path = fs::absolute(root).lexically_normal();
    const fs::path resolved = (root_path / rest.substr(slash + 1)).lexically_normal();
    const fs::path relative = resolved.lexically_relative(root_path);
    if (relative.empty() || *relative.begin() == "..") {
      throw fail("escapes the package root '" + root_path.string() + "'");
    }
    return resolved.string();
  }
  if (StartsWith(uri, "file://")) {
    std::string rest = uri.substr(7);
    if (StartsWith(rest, "localhost/")) rest = rest.substr(9);
    const std::optional<std::string> path = PercentDecode(rest);
    if (!path) throw fail("malformed percent-escape");
    if (path->empty() || path->front() != '/') {
      throw fail("a file:// URI must name an absolute path (file:///path)");
    }
    return Normalized(*path);
  }
  const std::size_t scheme_end = uri.find("://");
  if (scheme_end != std::string::npos && scheme_end > 0 && uri.find('/') == scheme_end + 1) {
    throw fail("unsupported URI scheme '" + uri.substr(0, scheme_end) +
               "' (uamp reads package://uamp/, file:// and paths)");
  }
  const fs::path path(uri);
  return Normalized(path.is_absolute() ? path : fs::path(base_dir) / path);
}

UrdfImport LoadUrdfString(const std::string& xml, const std::string& base_dir,
                          const UrdfImportOptions& options, const std::string& document_name) {
  internal::UrdfDocument doc = internal::CheckUrdfDocument(xml, document_name);

  std::vector<std::string> urdfdom_messages;
  const urdf::ModelInterfaceSharedPtr urdf_model =
      ParseWithUrdfdom(doc.normalized_xml, &urdfdom_messages);
  if (!urdf_model) {
    std::string detail;
    for (const std::string& m : urdfdom_messages) detail += (detail.empty() ? "" : "; ") + m;
    throw UrdfError(document_name, 0, "",
                    "urdfdom rejected the robot description: " +
                        (detail.empty() ? std::string("no reason given") : detail));
  }

  UrdfImport result;
  result.warnings = std::move(doc.warnings);
  for (const std::string& m : urdfdom_messages) result.warnings.push_back("urdfdom: " + m);
  result.robot = doc.robot;
  MeshProblems problems(document_name, options);
  auto model = std::make_shared<Model>(doc.robot_name);

  for (std::size_t i = 0; i < doc.link_names.size(); ++i) {
    const std::string& name = doc.link_names[i];
    const int line = doc.link_lines[i];
    const urdf::LinkConstSharedPtr in = urdf_model->getLink(name);
    if (!in) throw UrdfError(document_name, line, Quoted("link", name), "lost by urdfdom");
    Link link;
    link.name = name;
    if (in->inertial) {
      link.inertial = ToInertial(*in->inertial);
      if (const std::optional<std::string> problem = InertiaProblem(link.inertial.I_Cm_L)) {
        result.warnings.push_back(Compose(document_name, line, Quoted("link", name), *problem));
      }
    }
    // The line of a shape's geometry element, for messages (the link's line if unknown).
    const auto shape_line = [&](const std::vector<std::vector<int>>& lines, std::size_t s) {
      return s < lines[i].size() ? lines[i][s] : line;
    };
    for (std::size_t s = 0; s < in->visual_array.size(); ++s) {
      const urdf::VisualSharedPtr& visual = in->visual_array[s];
      if (!visual || !visual->geometry) continue;
      link.visuals.push_back(
          Shape{visual->name, ToIsometry(visual->origin),
                ToGeometry(*visual->geometry, name, shape_line(doc.visual_lines, s), base_dir,
                           options, &problems)});
    }
    for (std::size_t s = 0; s < in->collision_array.size(); ++s) {
      const urdf::CollisionSharedPtr& collision = in->collision_array[s];
      if (!collision || !collision->geometry) continue;
      link.collisions.push_back(
          Shape{collision->name, ToIsometry(collision->origin),
                ToGeometry(*collision->geometry, name, shape_line(doc.collision_lines, s), base_dir,
                           options, &problems)});
    }
    model->AddLink(std::move(link));
  }

  std::map<std::string, std::string> mimic_source;
  for (std::size_t i = 0; i < doc.joint_names.size(); ++i) {
    const std::string& name = doc.joint_names[i];
    const int line = doc.joint_lines[i];
    const urdf::JointConstSharedPtr in = urdf_model->getJoint(name);
    if (!in) throw UrdfError(document_name, line, Quoted("joint", name), "lost by urdfdom");
    Joint joint;
    joint.name = name;
    joint.type = ToJointType(in->type);
    joint.parent_link = *model->FindLink(in->parent_link_name);
    joint.child_link = *model->FindLink(in->child_link_name);
    joint.X_PJ = ToIsometry(in->parent_to_joint_origin_transform);
    if (joint.type != JointType::kFixed) joint.axis_J = ToVector(in->axis);
    if (in->limits) {
      joint.limits.lower = in->limits->lower;
      joint.limits.upper = in->limits->upper;
      joint.limits.velocity = in->limits->velocity;
      joint.limits.effort = in->limits->effort;
    }
    if (in->dynamics) {
      joint.damping = in->dynamics->damping;
      joint.friction = in->dynamics->friction;
    }
    if (in->mimic) {
      joint.mimic = Mimic{-1, in->mimic->multiplier, in->mimic->offset};
      mimic_source[name] = in->mimic->joint_name;
    }
    joint.passive = doc.passive_joints.count(name) > 0;
    try {
      model->AddJoint(std::move(joint));
    } catch (const std::invalid_argument& e) {
      throw UrdfError(document_name, line, Quoted("joint", name), e.what());
    }
  }
  for (const auto& [name, source] : mimic_source) {
    model->mutable_joint(*model->FindJoint(name)).mimic->source_joint = *model->FindJoint(source);
  }
  try {
    model->Finalize();
  } catch (const std::invalid_argument& e) {
    throw UrdfError(document_name, 0, "robot", e.what());
  }

  for (std::string& w : problems.warnings()) result.warnings.push_back(std::move(w));
  result.model = std::move(model);
  return result;
}

UrdfImport LoadUrdfFile(const std::string& path, const UrdfImportOptions& options) {
  std::error_code error;
  const fs::file_status status = fs::status(path, error);
  if (error || !fs::exists(status)) throw UrdfError(path, 0, "", "URDF file does not exist");
  if (!fs::is_regular_file(status)) throw UrdfError(path, 0, "", "not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw UrdfError(path, 0, "", "cannot open the URDF file");
  std::ostringstream contents;
  contents << in.rdbuf();
  if (in.bad()) throw UrdfError(path, 0, "", "cannot read the URDF file");
  const std::string base_dir = fs::absolute(path).parent_path().string();
  return LoadUrdfString(contents.str(), base_dir, options, path);
}

}  // namespace uamp::planner
