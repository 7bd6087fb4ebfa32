#pragma once
// The part of a URDF that hudor-codegen needs, read element by element with tinyxml2 so that the
// file's element order (which fixes the order of q) is kept, and validated strictly: every error
// names the file, the line, the element and the offending value.

#include <array>
#include <limits>
#include <string>
#include <vector>

#include <hudor/core/error.hpp>

namespace hudor::codegen {

/// Thrown for any input hudor-codegen cannot turn into a correct header; what() is one line.
class CodegenError : public hudor::Error {
 public:
  using hudor::Error::Error;
};

enum class UrdfJointType { revolute, continuous, prismatic, fixed };

/// An <origin>: translation (m) and fixed-axis roll-pitch-yaw (rad), R = Rz(yaw) Ry(pitch) Rx(roll).
struct UrdfPose {
  std::array<double, 3> xyz{0.0, 0.0, 0.0};
  std::array<double, 3> rpy{0.0, 0.0, 0.0};
};

struct UrdfJoint {
  std::string name;
  UrdfJointType type = UrdfJointType::fixed;
  std::string parent;
  std::string child;
  UrdfPose origin;
  std::array<double, 3> axis{1.0, 0.0, 0.0};  // normalised for movable joints
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
  double velocity = std::numeric_limits<double>::infinity();  // rad/s or m/s
  double effort = std::numeric_limits<double>::infinity();    // N m or N
  bool is_mimic = false;
  std::string mimic_leader;
  double mimic_multiplier = 1.0;
  double mimic_offset = 0.0;
  int line = 0;
};

enum class UrdfShape { box, cylinder, sphere };

struct UrdfCollision {
  std::string link;
  UrdfShape shape = UrdfShape::box;
  std::array<double, 3> size{0.0, 0.0, 0.0};  // box extents; cylinder radius, length; sphere radius
  UrdfPose origin;
  int line = 0;
};

struct UrdfModel {
  std::string file;        // as given on the command line (for messages)
  std::string robot_name;
  std::vector<std::string> links;  // in element order
  std::vector<int> link_lines;
  std::vector<UrdfJoint> joints;   // in element order
  std::vector<UrdfCollision> collisions;
  std::vector<std::string> unsupported_collisions;  // "link 'x' line N: mesh", reported unless skipped
};

/// Reads and validates a URDF file. Throws CodegenError with a one-line message.
UrdfModel read_urdf(const std::string& path);

/// urdfdom as a second opinion, after our own checks (whose messages are more precise): it must
/// accept the file too. Its console output is silenced so that the user sees one line.
void check_with_urdfdom(const UrdfModel& model);

}  // namespace hudor::codegen
