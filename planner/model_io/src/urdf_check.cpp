// The XML-level check of a URDF document (tinyxml2), run before urdfdom: urdfdom reports
// problems on the console without line numbers and returns null, so everything a user can get
// wrong is caught here first with the file, the line and the element.

#include <tinyxml2.h>

#include <charconv>
#include <cmath>
#include <map>
#include <optional>
#include <sstream>

#include "urdf_internal.h"

namespace uamp::planner::internal {

std::string Quoted(const std::string& kind, const std::string& name) {
  return kind + " '" + name + "'";
}

namespace {

using tinyxml2::XMLElement;

bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

std::vector<std::string> SplitWhitespace(const std::string& text) {
  std::vector<std::string> tokens;
  std::size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && IsSpace(text[i])) ++i;
    std::size_t j = i;
    while (j < text.size() && !IsSpace(text[j])) ++j;
    if (j > i) tokens.push_back(text.substr(i, j - i));
    i = j;
  }
  return tokens;
}

// A finite number, the whole token ("+1" allowed, as urdfdom allows it).
std::optional<double> ParseNumber(std::string token) {
  if (!token.empty() && token.front() == '+') token.erase(0, 1);
  if (token.empty()) return std::nullopt;
  double value = 0.0;
  const char* end = token.data() + token.size();
  const auto [ptr, error] = std::from_chars(token.data(), end, value);
  if (error != std::errc() || ptr != end || !std::isfinite(value)) return std::nullopt;
  return value;
}

enum class Sign { kAny, kNonNegative, kPositive };

class Checker {
 public:
  explicit Checker(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void Fail(const XMLElement* at, const std::string& element,
                         const std::string& problem) const {
    throw UrdfError(file_, at != nullptr ? at->GetLineNum() : 0, element, problem);
  }

  void Warn(const XMLElement* at, const std::string& element, const std::string& problem) {
    warnings_.push_back(
        UrdfError(file_, at != nullptr ? at->GetLineNum() : 0, element, problem).what());
  }
  std::vector<std::string>& warnings() { return warnings_; }

  // A required, non-empty attribute.
  std::string Required(const XMLElement* e, const char* attribute,
                       const std::string& element) const {
    const char* value = e->Attribute(attribute);
    if (value == nullptr) {
      Fail(
          e, element,
          std::string("<") + e->Name() + "> is missing the required attribute '" + attribute + "'");
    }
    if (*value == '\0') {
      Fail(e, element, std::string("<") + e->Name() + "> attribute '" + attribute + "' is empty");
    }
    return value;
  }

  // `count` numbers from an attribute; `fallback` when the attribute is absent (and not required).
  std::vector<double> Numbers(const XMLElement* e, const char* attribute, int count,
                              const std::string& element, bool required, Sign sign,
                              std::vector<double> fallback = {}) const {
    const char* value = e->Attribute(attribute);
    if (value == nullptr) {
      if (required) {
        Fail(e, element,
             std::string("<") + e->Name() + "> is missing the required attribute '" + attribute +
                 "'");
      }
      fallback.resize(count, 0.0);
      return fallback;
    }
    const std::vector<std::string> tokens = SplitWhitespace(value);
    std::vector<double> numbers;
    bool ok = static_cast<int>(tokens.size()) == count;
    for (std::size_t i = 0; ok && i < tokens.size(); ++i) {
      const std::optional<double> number = ParseNumber(tokens[i]);
      ok = number.has_value() &&
           (sign == Sign::kAny || (sign == Sign::kNonNegative && *number >= 0) ||
            (sign == Sign::kPositive && *number > 0));
      if (ok) numbers.push_back(*number);
    }
    if (!ok) {
      const char* what = sign == Sign::kPositive      ? "positive"
                         : sign == Sign::kNonNegative ? "non-negative finite"
                                                      : "finite";
      std::ostringstream s;
      s << "<" << e->Name() << "> attribute '" << attribute << "' must be " << count << " " << what
        << (count == 1 ? " number" : " numbers") << ", got '" << value << "'";
      Fail(e, element, s.str());
    }
    return numbers;
  }

  double Number(const XMLElement* e, const char* attribute, const std::string& element,
                bool required, Sign sign, double fallback = 0.0) const {
    return Numbers(e, attribute, 1, element, required, sign, {fallback})[0];
  }

  void Origin(const XMLElement* parent, const std::string& element) const {
    const XMLElement* origin = parent->FirstChildElement("origin");
    if (origin == nullptr) return;
    Numbers(origin, "xyz", 3, element, false, Sign::kAny);
    Numbers(origin, "rpy", 3, element, false, Sign::kAny);
  }

 private:
  std::string file_;
  std::vector<std::string> warnings_;
};

void CheckGeometry(const Checker& c, const XMLElement* shape_element, const std::string& element) {
  const std::string what = std::string("<") + shape_element->Name() + ">";
  const XMLElement* geometry = shape_element->FirstChildElement("geometry");
  if (geometry == nullptr) c.Fail(shape_element, element, what + " has no <geometry>");
  const XMLElement* shape = geometry->FirstChildElement();
  if (shape == nullptr) c.Fail(geometry, element, what + " <geometry> names no shape");
  const std::string type = shape->Name();
  if (type == "box") {
    c.Numbers(shape, "size", 3, element, true, Sign::kPositive);
  } else if (type == "cylinder") {
    c.Number(shape, "radius", element, true, Sign::kPositive);
    c.Number(shape, "length", element, true, Sign::kPositive);
  } else if (type == "sphere") {
    c.Number(shape, "radius", element, true, Sign::kPositive);
  } else if (type == "mesh") {
    c.Required(shape, "filename", element);
    c.Numbers(shape, "scale", 3, element, false, Sign::kPositive, {1.0, 1.0, 1.0});
  } else {
    c.Fail(shape, element,
           "unknown geometry type <" + type + "> (URDF has box, cylinder, sphere and mesh)");
  }
}

void CheckLink(const Checker& c, const XMLElement* link, const std::string& element) {
  if (const XMLElement* inertial = link->FirstChildElement("inertial")) {
    c.Origin(inertial, element);
    const XMLElement* mass = inertial->FirstChildElement("mass");
    if (mass == nullptr) c.Fail(inertial, element, "<inertial> has no <mass>");
    c.Number(mass, "value", element, true, Sign::kNonNegative);
    const XMLElement* inertia = inertial->FirstChildElement("inertia");
    if (inertia == nullptr) c.Fail(inertial, element, "<inertial> has no <inertia>");
    for (const char* a : {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"}) {
      c.Number(inertia, a, element, true, Sign::kAny);
    }
  }
  for (const char* kind : {"visual", "collision"}) {
    for (const XMLElement* shape = link->FirstChildElement(kind); shape != nullptr;
         shape = shape->NextSiblingElement(kind)) {
      c.Origin(shape, element);
      CheckGeometry(c, shape, element);
    }
  }
}

bool ParseBool(const std::string& text, bool* value) {
  if (text == "true" || text == "1") {
    *value = true;
    return true;
  }
  if (text == "false" || text == "0") {
    *value = false;
    return true;
  }
  return false;
}

// tinyxml2's error as a short sentence: "mismatched end tag (XMLElement name=link)".
std::string XmlError(const tinyxml2::XMLDocument& doc) {
  std::string what;
  switch (doc.ErrorID()) {
    case tinyxml2::XML_ERROR_EMPTY_DOCUMENT:
      return "the document is empty";
    case tinyxml2::XML_ERROR_MISMATCHED_ELEMENT:
      what = "mismatched end tag";
      break;
    case tinyxml2::XML_ERROR_PARSING_ELEMENT:
      what = "cannot parse an element (unclosed tag?)";
      break;
    case tinyxml2::XML_ERROR_PARSING_ATTRIBUTE:
      what = "cannot parse an attribute";
      break;
    case tinyxml2::XML_ERROR_PARSING_TEXT:
      what = "cannot parse text";
      break;
    case tinyxml2::XML_ERROR_PARSING_COMMENT:
      what = "cannot parse a comment";
      break;
    case tinyxml2::XML_ELEMENT_DEPTH_EXCEEDED:
      what = "elements nested too deeply";
      break;
    default:
      what = doc.ErrorName();
      break;
  }
  // ErrorStr() reads "Error=... ErrorID=... Line number=N: detail"; keep the detail.
  const std::string full = doc.ErrorStr() != nullptr ? doc.ErrorStr() : "";
  const std::size_t line = full.find("Line number=");
  const std::size_t colon = line == std::string::npos ? line : full.find(": ", line);
  if (colon != std::string::npos && colon + 2 < full.size())
    what += " (" + full.substr(colon + 2) + ")";
  return what;
}

struct JointInfo {
  const XMLElement* xml = nullptr;
  std::string name;
  std::string type;
  std::string parent;
  std::string child;
};

}  // namespace

UrdfDocument CheckUrdfDocument(const std::string& xml, const std::string& file) {
  Checker c(file);
  tinyxml2::XMLDocument doc;
  doc.Parse(xml.data(), xml.size());
  if (doc.Error()) throw UrdfError(file, doc.ErrorLineNum(), "", "malformed XML: " + XmlError(doc));
  XMLElement* robot = doc.RootElement();
  if (robot == nullptr) throw UrdfError(file, 0, "", "the document has no root element");
  if (std::string(robot->Name()) != "robot") {
    c.Fail(robot, "",
           std::string("the root element is <") + robot->Name() +
               ">; a URDF's root element is <robot>");
  }
  UrdfDocument result;
  result.robot_name = c.Required(robot, "name", "robot");

  // Links.
  std::map<std::string, int> link_line;
  for (const XMLElement* link = robot->FirstChildElement("link"); link != nullptr;
       link = link->NextSiblingElement("link")) {
    const std::string name = c.Required(link, "name", "link");
    const std::string element = Quoted("link", name);
    if (auto it = link_line.find(name); it != link_line.end()) {
      c.Fail(link, element,
             "duplicate link name (first defined at line " + std::to_string(it->second) + ")");
    }
    link_line[name] = link->GetLineNum();
    CheckLink(c, link, element);
    result.link_names.push_back(name);
    result.link_lines.push_back(link->GetLineNum());
    for (const bool visual : {true, false}) {
      std::vector<int>& lines =
          visual ? result.visual_lines.emplace_back() : result.collision_lines.emplace_back();
      const char* kind = visual ? "visual" : "collision";
      for (const XMLElement* shape = link->FirstChildElement(kind); shape != nullptr;
           shape = shape->NextSiblingElement(kind)) {
        lines.push_back(shape->FirstChildElement("geometry")->FirstChildElement()->GetLineNum());
      }
    }
  }
  if (result.link_names.empty()) c.Fail(robot, "robot", "the robot has no <link>");

  // Joints.
  std::vector<JointInfo> joints;
  std::map<std::string, int> joint_index;
  for (XMLElement* joint = robot->FirstChildElement("joint"); joint != nullptr;
       joint = joint->NextSiblingElement("joint")) {
    JointInfo info;
    info.xml = joint;
    info.name = c.Required(joint, "name", "joint");
    const std::string element = Quoted("joint", info.name);
    if (auto it = joint_index.find(info.name); it != joint_index.end()) {
      c.Fail(joint, element,
             "duplicate joint name (first defined at line " +
                 std::to_string(joints[it->second].xml->GetLineNum()) + ")");
    }
    info.type = c.Required(joint, "type", element);
    const bool movable =
        info.type == "revolute" || info.type == "continuous" || info.type == "prismatic";
    if (info.type == "floating" || info.type == "planar") {
      c.Fail(joint, element,
             "joint type '" + info.type +
                 "' is not supported (uamp reads revolute, continuous, prismatic and fixed)");
    }
    if (!movable && info.type != "fixed") {
      c.Fail(joint, element,
             "unknown joint type '" + info.type +
                 "' (URDF types are revolute, continuous, prismatic, fixed, floating, planar)");
    }
    for (const char* end : {"parent", "child"}) {
      const XMLElement* e = joint->FirstChildElement(end);
      if (e == nullptr) c.Fail(joint, element, std::string("has no <") + end + "> link");
      const std::string link = c.Required(e, "link", element);
      if (!link_line.count(link)) {
        c.Fail(e, element, std::string(end) + " link '" + link + "' does not exist");
      }
      (std::string(end) == "parent" ? info.parent : info.child) = link;
    }
    if (info.parent == info.child) {
      c.Fail(joint, element, "joins link '" + info.parent + "' to itself");
    }
    c.Origin(joint, element);
    if (const XMLElement* axis = joint->FirstChildElement("axis"); axis != nullptr) {
      const std::vector<double> a =
          c.Numbers(axis, "xyz", 3, element, false, Sign::kAny, {1, 0, 0});
      if (movable && std::hypot(a[0], a[1], a[2]) < 1e-12) {
        c.Fail(axis, element, "<axis> xyz must not be zero");
      }
    }
    XMLElement* limit = joint->FirstChildElement("limit");
    if (limit == nullptr && (info.type == "revolute" || info.type == "prismatic")) {
      c.Fail(joint, element, "a " + info.type + " joint needs a <limit>");
    }
    if (limit != nullptr) {
      const double lower = c.Number(limit, "lower", element, false, Sign::kAny);
      const double upper = c.Number(limit, "upper", element, false, Sign::kAny);
      if (info.type != "continuous" && info.type != "fixed" && lower > upper) {
        c.Fail(
            limit, element,
            "<limit> lower " + std::to_string(lower) + " is above upper " + std::to_string(upper));
      }
      for (const char* a : {"effort", "velocity"}) {
        c.Number(limit, a, element, false, Sign::kNonNegative);
        // urdfdom insists on both; "not given" is 0 in our model.
        if (limit->Attribute(a) == nullptr) limit->SetAttribute(a, "0");
      }
    }
    if (XMLElement* dynamics = joint->FirstChildElement("dynamics"); dynamics != nullptr) {
      for (const char* a : {"damping", "friction"}) {
        c.Number(dynamics, a, element, false, Sign::kNonNegative);
        if (dynamics->Attribute(a) == nullptr) dynamics->SetAttribute(a, "0");
      }
    }
    if (const XMLElement* mimic = joint->FirstChildElement("mimic"); mimic != nullptr) {
      c.Required(mimic, "joint", element);
      c.Number(mimic, "multiplier", element, false, Sign::kAny, 1.0);
      c.Number(mimic, "offset", element, false, Sign::kAny);
    }
    for (const XMLElement* ext = joint->FirstChildElement("uamp"); ext != nullptr;
         ext = ext->NextSiblingElement("uamp")) {
      for (const tinyxml2::XMLAttribute* a = ext->FirstAttribute(); a != nullptr; a = a->Next()) {
        const std::string attribute = a->Name();
        if (attribute == "passive") {
          bool passive = false;
          if (!ParseBool(a->Value(), &passive)) {
            c.Fail(
                ext, element,
                std::string("<uamp> passive must be 'true' or 'false', got '") + a->Value() + "'");
          }
          if (passive) {
            result.passive_joints.insert(info.name);
          } else {
            result.passive_joints.erase(info.name);
          }
        } else {
          c.Warn(ext, element, "<uamp> attribute '" + attribute + "' is not known (ignored)");
        }
      }
    }
    joint_index[info.name] = static_cast<int>(joints.size());
    joints.push_back(std::move(info));
  }

  // Mimic sources, now that every joint is known.
  for (const JointInfo& info : joints) {
    const XMLElement* mimic = info.xml->FirstChildElement("mimic");
    if (mimic == nullptr) continue;
    const std::string element = Quoted("joint", info.name);
    if (info.type == "fixed") c.Fail(mimic, element, "a fixed joint cannot mimic another joint");
    const std::string source = mimic->Attribute("joint");
    auto it = joint_index.find(source);
    if (it == joint_index.end()) {
      c.Fail(mimic, element, "mimics joint '" + source + "', which does not exist");
    }
    if (source == info.name) c.Fail(mimic, element, "mimics itself");
    const JointInfo& s = joints[it->second];
    if (s.type == "fixed") c.Fail(mimic, element, "mimics joint '" + source + "', which is fixed");
    if (s.xml->FirstChildElement("mimic") != nullptr) {
      c.Fail(mimic, element, "mimics joint '" + source + "', which is itself a mimic joint");
    }
  }

  // The tree: one parent per link, no loops, one root.
  std::map<std::string, int> parent_joint;  // Child link -> joint index.
  for (int j = 0; j < static_cast<int>(joints.size()); ++j) {
    const JointInfo& info = joints[j];
    if (auto it = parent_joint.find(info.child); it != parent_joint.end()) {
      c.Fail(info.xml, Quoted("joint", info.name),
             "link '" + info.child + "' already has the parent joint '" + joints[it->second].name +
                 "' (a link has one parent)");
    }
    parent_joint[info.child] = j;
  }
  const int num_links = static_cast<int>(result.link_names.size());
  for (const JointInfo& info : joints) {
    // Walk up from the parent; reaching the child again closes a loop. At most num_links steps:
    // a loop elsewhere above is reported when its own joints are checked.
    std::string path = info.child + " -> " + info.parent;
    std::string link = info.parent;
    for (int step = 0; step < num_links; ++step) {
      auto it = parent_joint.find(link);
      if (it == parent_joint.end()) break;
      link = joints[it->second].parent;
      path += " -> " + link;
      if (link == info.child) {
        c.Fail(info.xml, Quoted("joint", info.name),
               "closes a kinematic loop (child to parent: " + path + ")");
      }
    }
  }
  std::vector<std::string> roots;
  for (const std::string& name : result.link_names) {
    if (!parent_joint.count(name)) roots.push_back(name);
  }
  if (roots.size() > 1) {
    c.Fail(robot, "robot",
           "links '" + roots[0] + "' and '" + roots[1] +
               "' are both roots (not the child of any joint); a URDF is one tree");
  }

  // The robot-level declaration.
  int declarations = 0;
  for (const XMLElement* ext = robot->FirstChildElement("uamp"); ext != nullptr;
       ext = ext->NextSiblingElement("uamp")) {
    if (++declarations > 1) c.Fail(ext, "robot", "more than one robot-level <uamp> element");
    const auto movable_joint = [&](const std::string& name, const char* attribute) {
      auto it = joint_index.find(name);
      if (it == joint_index.end()) {
        c.Fail(ext, "robot",
               std::string("<uamp> ") + attribute + " names joint '" + name +
                   "', which does not exist");
      }
      if (joints[it->second].type == "fixed") {
        c.Fail(ext, "robot",
               std::string("<uamp> ") + attribute + " names joint '" + name + "', which is fixed");
      }
    };
    for (const tinyxml2::XMLAttribute* a = ext->FirstAttribute(); a != nullptr; a = a->Next()) {
      const std::string attribute = a->Name();
      const std::string value = a->Value();
      if (attribute == "end_effector") {
        if (!link_line.count(value)) {
          c.Fail(ext, "robot",
                 "<uamp> end_effector names link '" + value + "', which does not exist");
        }
        result.robot.end_effector = value;
      } else if (attribute == "gripper_joint") {
        movable_joint(value, "gripper_joint");
        result.robot.gripper_joint = value;
      } else if (attribute == "arm_joints") {
        for (const std::string& name : SplitWhitespace(value)) {
          movable_joint(name, "arm_joints");
          for (const std::string& seen : result.robot.arm_joints) {
            if (seen == name) {
              c.Fail(ext, "robot", "<uamp> arm_joints names joint '" + name + "' twice");
            }
          }
          result.robot.arm_joints.push_back(name);
        }
      } else {
        c.Warn(ext, "robot", "<uamp> attribute '" + attribute + "' is not known (ignored)");
      }
    }
  }

  for (const JointInfo& info : joints) {
    result.joint_names.push_back(info.name);
    result.joint_lines.push_back(info.xml->GetLineNum());
  }
  result.warnings = std::move(c.warnings());
  tinyxml2::XMLPrinter printer;
  doc.Print(&printer);
  result.normalized_xml = printer.CStr();
  return result;
}

}  // namespace uamp::planner::internal
