#include "urdf_model.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <console_bridge/console.h>

#include "hudor/core/files.hpp"
#include <tinyxml2.h>
#include <urdf_parser/urdf_parser.h>

namespace hudor::codegen {
namespace {

using tinyxml2::XMLElement;

// "<joint name="j1">" or "<link name="l">", the element a message points at.
std::string describe(const XMLElement* e) {
  std::string d = "<";
  d += e->Name();
  if (const char* n = e->Attribute("name")) {
    d += " name=\"";
    d += n;
    d += "\"";
  }
  d += ">";
  return d;
}

class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const XMLElement* e, const std::string& what) const {
    std::ostringstream m;
    m << file_;
    if (e != nullptr) m << ":" << e->GetLineNum() << ": " << describe(e);
    m << ": " << what;
    throw CodegenError(m.str());
  }

  // Where an attribute sits inside its owner: "<joint name="j"> <origin xyz>".
  [[noreturn]] void fail_attr(const XMLElement* owner, const XMLElement* e, const char* attr,
                              const std::string& what) const {
    std::ostringstream m;
    m << file_ << ":" << e->GetLineNum() << ": " << describe(owner);
    if (owner != e) m << " <" << e->Name() << ">";
    m << " attribute '" << attr << "' " << what;
    throw CodegenError(m.str());
  }

  std::string required_string(const XMLElement* owner, const XMLElement* e, const char* attr) const {
    const char* v = e->Attribute(attr);
    if (v == nullptr) fail_attr(owner, e, attr, "is missing");
    if (*v == '\0') fail_attr(owner, e, attr, "is empty");
    return v;
  }

  // Parses exactly `n` finite numbers separated by white space.
  template <std::size_t N>
  std::array<double, N> numbers(const XMLElement* owner, const XMLElement* e, const char* attr,
                                const char* text) const {
    std::array<double, N> out{};
    const char* p = text;
    for (std::size_t i = 0; i < N; ++i) {
      while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r') ++p;
      if (*p == '\0')
        fail_attr(owner, e, attr, "= \"" + std::string(text) + "\": expected " + std::to_string(N) + " numbers");
      char* end = nullptr;
      errno = 0;
      const double v = std::strtod(p, &end);
      const bool delimited = end != p && (*end == '\0' || *end == ' ' || *end == '\t' || *end == '\n' || *end == '\r');
      if (!delimited)
        fail_attr(owner, e, attr, "= \"" + std::string(text) + "\": not a number");
      if (!std::isfinite(v) || errno == ERANGE)
        fail_attr(owner, e, attr, "= \"" + std::string(text) + "\": not a finite number");
      out[i] = v;
      p = end;
    }
    while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r') ++p;
    if (*p != '\0')
      fail_attr(owner, e, attr, "= \"" + std::string(text) + "\": expected " + std::to_string(N) + " numbers");
    return out;
  }

  double number(const XMLElement* owner, const XMLElement* e, const char* attr) const {
    const char* v = e->Attribute(attr);
    if (v == nullptr) fail_attr(owner, e, attr, "is missing");
    return numbers<1>(owner, e, attr, v)[0];
  }

  double number_or(const XMLElement* owner, const XMLElement* e, const char* attr, double fallback) const {
    const char* v = e->Attribute(attr);
    if (v == nullptr) return fallback;
    return numbers<1>(owner, e, attr, v)[0];
  }

  UrdfPose pose(const XMLElement* owner, const XMLElement* parent) const {
    UrdfPose p;
    const XMLElement* o = parent->FirstChildElement("origin");
    if (o == nullptr) return p;
    if (o->NextSiblingElement("origin") != nullptr) fail(owner, "more than one <origin>");
    if (const char* xyz = o->Attribute("xyz")) p.xyz = numbers<3>(owner, o, "xyz", xyz);
    if (const char* rpy = o->Attribute("rpy")) p.rpy = numbers<3>(owner, o, "rpy", rpy);
    return p;
  }

  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

UrdfJoint read_joint(const Reader& r, const XMLElement* e) {
  UrdfJoint j;
  j.line = e->GetLineNum();
  j.name = r.required_string(e, e, "name");
  const std::string type = r.required_string(e, e, "type");
  if (type == "revolute") {
    j.type = UrdfJointType::revolute;
  } else if (type == "continuous") {
    j.type = UrdfJointType::continuous;
  } else if (type == "prismatic") {
    j.type = UrdfJointType::prismatic;
  } else if (type == "fixed") {
    j.type = UrdfJointType::fixed;
  } else if (type == "floating" || type == "planar") {
    r.fail(e, "joint type '" + type + "' is not supported (hudor-codegen handles revolute, continuous, prismatic and fixed)");
  } else {
    r.fail(e, "unknown joint type '" + type + "'");
  }
  const XMLElement* parent = e->FirstChildElement("parent");
  const XMLElement* child = e->FirstChildElement("child");
  if (parent == nullptr) r.fail(e, "missing <parent link=...>");
  if (child == nullptr) r.fail(e, "missing <child link=...>");
  j.parent = r.required_string(e, parent, "link");
  j.child = r.required_string(e, child, "link");
  j.origin = r.pose(e, e);

  if (const XMLElement* axis = e->FirstChildElement("axis")) {
    const char* xyz = axis->Attribute("xyz");
    if (xyz == nullptr) r.fail_attr(e, axis, "xyz", "is missing");
    j.axis = r.numbers<3>(e, axis, "xyz", xyz);
  }
  if (j.type != UrdfJointType::fixed) {
    const double n = std::sqrt(j.axis[0] * j.axis[0] + j.axis[1] * j.axis[1] + j.axis[2] * j.axis[2]);
    if (!(n > 1e-12)) {
      std::ostringstream v;
      v.precision(17);
      v << j.axis[0] << " " << j.axis[1] << " " << j.axis[2];
      r.fail(e, "<axis xyz=\"" + v.str() + "\"> is a zero axis");
    }
    for (double& a : j.axis) a /= n;
  }

  const XMLElement* limit = e->FirstChildElement("limit");
  if (j.type == UrdfJointType::revolute || j.type == UrdfJointType::prismatic) {
    if (limit == nullptr) r.fail(e, "a " + type + " joint needs a <limit>");
  }
  if (limit != nullptr && j.type != UrdfJointType::fixed) {
    j.effort = r.number(e, limit, "effort");
    j.velocity = r.number(e, limit, "velocity");
    if (j.effort < 0) r.fail_attr(e, limit, "effort", "= " + std::string(limit->Attribute("effort")) + " is negative");
    if (j.velocity < 0)
      r.fail_attr(e, limit, "velocity", "= " + std::string(limit->Attribute("velocity")) + " is negative");
    if (j.type != UrdfJointType::continuous) {
      // URDF's defaults for absent lower/upper are 0.
      j.lower = r.number_or(e, limit, "lower", 0.0);
      j.upper = r.number_or(e, limit, "upper", 0.0);
      if (j.lower > j.upper) {
        std::ostringstream v;
        v.precision(17);
        v << "lower=\"" << j.lower << "\" upper=\"" << j.upper << "\"";
        r.fail(e, "inverted <limit " + v.str() + ">");
      }
    }
  }
  if (const XMLElement* mimic = e->FirstChildElement("mimic")) {
    if (j.type == UrdfJointType::fixed) r.fail(e, "a fixed joint cannot <mimic>");
    j.is_mimic = true;
    j.mimic_leader = r.required_string(e, mimic, "joint");
    j.mimic_multiplier = r.number_or(e, mimic, "multiplier", 1.0);
    j.mimic_offset = r.number_or(e, mimic, "offset", 0.0);
  }
  return j;
}

void read_collisions(const Reader& r, const XMLElement* link_e, const std::string& link, UrdfModel& m) {
  for (const XMLElement* c = link_e->FirstChildElement("collision"); c != nullptr;
       c = c->NextSiblingElement("collision")) {
    const XMLElement* g = c->FirstChildElement("geometry");
    if (g == nullptr) r.fail(link_e, "<collision> without <geometry>");
    const XMLElement* s = g->FirstChildElement();
    if (s == nullptr) r.fail(link_e, "empty <geometry>");
    UrdfCollision col;
    col.link = link;
    col.line = c->GetLineNum();
    col.origin = r.pose(link_e, c);
    const std::string kind = s->Name();
    if (kind == "box") {
      col.shape = UrdfShape::box;
      const char* size = s->Attribute("size");
      if (size == nullptr) r.fail_attr(link_e, s, "size", "is missing");
      col.size = r.numbers<3>(link_e, s, "size", size);
    } else if (kind == "cylinder") {
      col.shape = UrdfShape::cylinder;
      col.size = {r.number(link_e, s, "radius"), r.number(link_e, s, "length"), 0.0};
    } else if (kind == "sphere") {
      col.shape = UrdfShape::sphere;
      col.size = {r.number(link_e, s, "radius"), 0.0, 0.0};
    } else {
      m.unsupported_collisions.push_back(r.file() + ":" + std::to_string(s->GetLineNum()) + ": " +
                                         describe(link_e) + " <collision> <" + kind + ">");
      continue;
    }
    for (double v : col.size)
      if (v < 0) r.fail(link_e, "<" + kind + "> has a negative size");
    m.collisions.push_back(col);
  }
}

}  // namespace

void check_with_urdfdom(const UrdfModel& m) {
  const std::string& path = m.file;
  console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE);
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(path);
  if (!model) throw CodegenError(m.file + ": urdfdom rejects the file (run check_urdf on it for details)");
  if (model->joints_.size() != m.joints.size() || model->links_.size() != m.links.size())
    throw CodegenError(m.file + ": urdfdom reads " + std::to_string(model->joints_.size()) + " joints and " +
                       std::to_string(model->links_.size()) + " links, hudor-codegen " +
                       std::to_string(m.joints.size()) + " and " + std::to_string(m.links.size()));
}

UrdfModel read_urdf(const std::string& path) {
  UrdfModel m;
  m.file = path;
  const Reader r(path);
  hudor::check_input_file<CodegenError>(path);  // a FIFO would block; /dev/null is no URDF
  tinyxml2::XMLDocument doc;
  const tinyxml2::XMLError status = doc.LoadFile(path.c_str());
  if (status != tinyxml2::XML_SUCCESS) {
    std::string detail = doc.ErrorStr() != nullptr ? doc.ErrorStr() : "";
    // tinyxml2 repeats the error id and line; keep its text on one line.
    for (char& ch : detail)
      if (ch == '\n' || ch == '\r') ch = ' ';
    throw CodegenError(path + ":" + std::to_string(doc.ErrorLineNum()) + ": malformed XML: " + detail);
  }
  const XMLElement* robot = doc.RootElement();
  if (robot == nullptr || std::string(robot->Name()) != "robot")
    throw CodegenError(path + ": the root element is not <robot>");
  m.robot_name = r.required_string(robot, robot, "name");

  std::set<std::string> link_set;
  for (const XMLElement* e = robot->FirstChildElement("link"); e != nullptr; e = e->NextSiblingElement("link")) {
    const std::string name = r.required_string(e, e, "name");
    if (!link_set.insert(name).second) r.fail(e, "duplicate link name '" + name + "'");
    m.links.push_back(name);
    m.link_lines.push_back(e->GetLineNum());
    read_collisions(r, e, name, m);
  }
  if (m.links.empty()) throw CodegenError(path + ": <robot name=\"" + m.robot_name + "\"> has no <link>");

  std::set<std::string> joint_set;
  std::map<std::string, std::string> parent_joint_of;  // child link -> joint
  for (const XMLElement* e = robot->FirstChildElement("joint"); e != nullptr; e = e->NextSiblingElement("joint")) {
    UrdfJoint j = read_joint(r, e);
    if (!joint_set.insert(j.name).second) r.fail(e, "duplicate joint name '" + j.name + "'");
    if (link_set.count(j.parent) == 0) r.fail(e, "parent link '" + j.parent + "' does not exist");
    if (link_set.count(j.child) == 0) r.fail(e, "child link '" + j.child + "' does not exist");
    if (j.parent == j.child) r.fail(e, "link '" + j.child + "' is its own parent");
    if (auto [it, fresh] = parent_joint_of.emplace(j.child, j.name); !fresh)
      r.fail(e, "link '" + j.child + "' already has parent joint '" + it->second + "' (a cycle or a second parent)");
    m.joints.push_back(std::move(j));
  }
  for (const UrdfJoint& j : m.joints) {
    if (!j.is_mimic) continue;
    if (joint_set.count(j.mimic_leader) == 0)
      throw CodegenError(path + ":" + std::to_string(j.line) + ": <joint name=\"" + j.name +
                         "\"> <mimic joint=\"" + j.mimic_leader + "\">: no such joint");
  }
  return m;
}

}  // namespace hudor::codegen
