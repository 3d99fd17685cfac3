#pragma once

/// @file
/// URDF import into Model (model.h).
///
/// Supported: links with inertials, visual and collision geometry (box, cylinder, sphere, mesh);
/// joints of type revolute, continuous, prismatic and fixed, with origin, axis, limits (lower,
/// upper, velocity, effort), dynamics (damping, friction) and mimic. Floating and planar joints are
/// errors. `<limit>` may omit `effort` and `velocity` (as PartNet-Mobility files do): they are
/// then 0, "not given".
///
/// uamp extensions (read from the XML; ignored by other URDF tools):
///   - `<uamp passive="true"/>` inside `<joint>`: Joint::passive.
///   - `<uamp end_effector="link" gripper_joint="joint" arm_joints="j1 j2 j3"/>` as a direct
///     child of `<robot>`: the RobotDeclaration. Every named link/joint must exist.
///
/// Conversions: an inertial's rotation is applied, I_Cm_L = R_LI · I · R_LIᵀ, p_LCm = the inertial
/// origin's xyz. Joint origins become X_PJ (X_JC is the identity). Shape origins become X_LG.
/// Mesh files are loaded through the mesh cache (mesh.h): scale applied, vertices in G.
///
/// Resource URIs (mesh filenames, ResolveResourceUri):
///   - `package://uamp/<path>` → `<package root>/<path>`; the package root is
///     UrdfImportOptions::package_root, else the environment variable UAMP_DATA_DIR, else the
///     compile-time UAMP_DEFAULT_DATA_DIR (the source tree). No other package is known.
///   - `file:///abs/path` → `/abs/path` (percent-escapes decoded).
///   - an absolute path is used as is; anything else is relative to the URDF file's folder.
/// A mesh that cannot be resolved or loaded adds one warning per (link, file), naming both; its
/// shapes stay in the model with a null Geometry::mesh (Geometry::mesh_file keeps the resolved
/// path, or the URI as written when it could not be resolved). Strict mode throws instead.
/// Flat mesh pieces (fewer than 4 non-coplanar points) get no convex piece, silently.

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "uamp/model/model.h"

namespace uamp::planner {

/// A URDF that cannot be imported: malformed XML, an invalid robot description, or (in strict
/// mode) a mesh that cannot be loaded. what() reads `<file>:<line>: <element>: <problem>`, e.g.
/// `robot.urdf:12: joint 'j2': parent link 'arm' does not exist` (line and element when known).
class UrdfError : public std::runtime_error {
 public:
  UrdfError(std::string file, int line, std::string element, const std::string& problem);
  /// The URDF file (or the name given to LoadUrdfString's document).
  const std::string& file() const { return file_; }
  /// 1-based line in the XML, or 0 when not known.
  int line() const { return line_; }
  /// The offending element, e.g. `joint 'j2'`, `link 'base'`, `robot`; empty when not known.
  const std::string& element() const { return element_; }
  /// The problem alone, without file, line and element.
  const std::string& problem() const { return problem_; }

 private:
  std::string file_;
  int line_;
  std::string element_;
  std::string problem_;
};

struct UrdfImportOptions {
  /// A mesh that is missing, outside the known package or unreadable throws UrdfError instead
  /// of adding a warning.
  bool strict = false;
  /// Read mesh files. When false, mesh geometries keep their resolved path with a null mesh and
  /// no warnings are raised for them.
  bool load_meshes = true;
  /// Fill Geometry::convex_pieces of mesh geometries.
  bool convex_pieces = true;
  /// Root that `package://uamp/` resolves to; empty: UAMP_DATA_DIR, else UAMP_DEFAULT_DATA_DIR.
  std::string package_root;
};

/// The robot-level `<uamp .../>` declaration; every field empty when absent.
struct RobotDeclaration {
  std::string end_effector;             ///< Link name of the end-effector frame.
  std::string gripper_joint;            ///< Joint name of the gripper's (driving) joint.
  std::vector<std::string> arm_joints;  ///< Joint names of the arm, base to tip as written.
};

struct UrdfImport {
  std::shared_ptr<Model> model;       ///< Finalized.
  std::vector<std::string> warnings;  ///< Recoverable problems, e.g. missing mesh files.
  RobotDeclaration robot;
};

/// Imports the URDF file at `path`. Relative mesh paths are relative to the file's folder.
/// Throws UrdfError (never crashes) on unreadable files, malformed XML (with the line number),
/// invalid robot descriptions (naming the element) and, in strict mode, unloadable meshes.
/// Thread-safe.
UrdfImport LoadUrdfFile(const std::string& path, const UrdfImportOptions& options = {});

/// As LoadUrdfFile for a document in memory; relative mesh paths are relative to `base_dir`.
/// `document_name` only labels error messages.
UrdfImport LoadUrdfString(const std::string& xml, const std::string& base_dir,
                          const UrdfImportOptions& options = {},
                          const std::string& document_name = "<string>");

/// The absolute, lexically normalised path a resource URI names (see the file comment).
/// Throws UrdfError (file() empty) for an unknown package, an unsupported scheme, a malformed
/// URI or a relative `file://` URI. Does not check that the file exists.
std::string ResolveResourceUri(const std::string& uri, const std::string& base_dir,
                               const UrdfImportOptions& options = {});

/// The root `package://uamp/` resolves to under `options` (see UrdfImportOptions::package_root).
std::string PackageRoot(const UrdfImportOptions& options = {});

}  // namespace uamp::planner
