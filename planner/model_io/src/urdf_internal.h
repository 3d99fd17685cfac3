#pragma once

// Private to the URDF importer: the XML-level check that runs before urdfdom.

#include <set>
#include <string>
#include <vector>

#include "uamp/model_io/urdf.h"

namespace uamp::planner::internal {

// What the XML pass learns about a document that urdfdom does not keep.
struct UrdfDocument {
  std::string robot_name;
  std::vector<std::string> link_names;  // File order.
  std::vector<int> link_lines;
  // Per link, per <visual> / <collision> in file order: the line of its shape element.
  std::vector<std::vector<int>> visual_lines;
  std::vector<std::vector<int>> collision_lines;
  std::vector<std::string> joint_names;  // File order.
  std::vector<int> joint_lines;
  std::set<std::string> passive_joints;
  RobotDeclaration robot;
  std::vector<std::string> warnings;
  // The document for urdfdom: optional attributes urdfdom insists on filled with their neutral
  // values (limit effort/velocity 0, dynamics damping/friction 0).
  std::string normalized_xml;
};

// Parses `xml` with tinyxml2 and checks everything that must fail with a message naming the
// element and line: well-formedness, required attributes, numbers (finite; sizes positive),
// joint types, link references, duplicates, the tree (one parent per link, no loops, one root),
// mimic sources and the uamp extension elements. Throws UrdfError labelled with `file`.
UrdfDocument CheckUrdfDocument(const std::string& xml, const std::string& file);

// "link 'name'", "joint 'name'".
std::string Quoted(const std::string& kind, const std::string& name);

}  // namespace uamp::planner::internal
