#pragma once
// Collision primitives of a generated robot model, taken from the URDF's <collision> elements.
// A generated model that has them exposes
//   static constexpr std::array<hudor::CollisionShape, N> collision_shapes;
// Only boxes, cylinders and spheres: the project's URDFs carry no meshes.

#include <array>
#include <cstdint>

namespace hudor {

enum class ShapeType : std::uint8_t { box, cylinder, sphere };

struct CollisionShape {
  ShapeType type;
  int link;                        // index into the model's link_names
  std::array<double, 3> size;      // box: full extents x, y, z; cylinder: radius, length, 0;
                                   // sphere: radius, 0, 0 (all in m)
  std::array<double, 3> xyz;       // shape origin in the link frame (m)
  std::array<double, 9> rotation;  // shape orientation in the link frame, row-major;
                                   // a cylinder's axis is the shape's z
};

}  // namespace hudor
