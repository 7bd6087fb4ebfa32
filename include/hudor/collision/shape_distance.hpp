#pragma once
// Signed distance and witness points between two collision primitives, through FCL 0.7, and
// between a primitive and a table half-space (closed form, FCL's half-space has no distance).

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <fcl/fcl.h>

#include "hudor/collision/error.hpp"
#include "hudor/collision/table.hpp"
#include "hudor/kinematics/collision_shape.hpp"

namespace hudor::collision {

/// The distance between two convex bodies a and b and its witness points, in the root frame.
struct PairDistance {
  double distance_m = 0;                          ///< signed: negative is the penetration depth
  Eigen::Vector3d point_a = Eigen::Vector3d::Zero();  ///< witness point on a (m)
  Eigen::Vector3d point_b = Eigen::Vector3d::Zero();  ///< witness point on b (m)
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();  ///< unit, a towards b: d distance = normal . (dp_b - dp_a)
};

/// FCL settings of a distance query. GJK stops when a step gains less than the tolerance. FCL 0.7
/// has two GJK implementations and each fails where the other does not (20,000 random poses of
/// Allegro-sized shapes, measured): its own (GST_INDEP) overestimates 0.4 % of box-box distances,
/// by up to 2.4 mm, while libccd is exact on them; libccd stops early on curved rims (1 % of
/// cylinder-cylinder distances off by up to 6e-7 m, box-cylinder 1.4e-8 m), where GST_INDEP is
/// never worse. So box-box pairs go to libccd, pairs with a cylinder to GST_INDEP; sphere pairs
/// are closed forms in both.
struct DistanceSettings {
  double gjk_tolerance_m = 1e-12;
};

/// The shape's pose in its link frame.
inline Eigen::Isometry3d shape_pose_in_link(const CollisionShape& shape) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(shape.rotation.data());
  t.translation() = Eigen::Map<const Eigen::Vector3d>(shape.xyz.data());
  return t;
}

/// The FCL geometry of a primitive; throws CollisionError for a non-positive or non-finite size.
inline std::shared_ptr<fcl::CollisionGeometryd> make_geometry(const CollisionShape& shape) {
  const int used = shape.type == ShapeType::box ? 3 : shape.type == ShapeType::cylinder ? 2 : 1;
  for (int i = 0; i < used; ++i) {
    if (!(shape.size[i] > 0) || !std::isfinite(shape.size[i])) {
      std::ostringstream s;
      s << "collision shape on link " << shape.link << ": size[" << i << "] = " << shape.size[i]
        << " must be positive and finite";
      throw CollisionError(s.str());
    }
  }
  switch (shape.type) {
    case ShapeType::box:
      return std::make_shared<fcl::Boxd>(shape.size[0], shape.size[1], shape.size[2]);
    case ShapeType::cylinder:
      return std::make_shared<fcl::Cylinderd>(shape.size[0], shape.size[1]);
    case ShapeType::sphere:
      break;
  }
  return std::make_shared<fcl::Sphered>(shape.size[0]);
}

/// The point of the shape (placed at pose, root frame) farthest along direction.
inline Eigen::Vector3d support_point(const CollisionShape& shape, const Eigen::Isometry3d& pose,
                                     const Eigen::Vector3d& direction) {
  const Eigen::Vector3d local = pose.linear().transpose() * direction;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  switch (shape.type) {
    case ShapeType::box:
      for (int i = 0; i < 3; ++i) p(i) = (local(i) >= 0 ? 0.5 : -0.5) * shape.size[i];
      break;
    case ShapeType::cylinder: {  // axis z, radius size[0], length size[1]
      p(2) = (local(2) >= 0 ? 0.5 : -0.5) * shape.size[1];
      const double radial = std::hypot(local(0), local(1));
      if (radial > 0) {
        p(0) = shape.size[0] * local(0) / radial;
        p(1) = shape.size[0] * local(1) / radial;
      }
      break;
    }
    case ShapeType::sphere:
      p = shape.size[0] * local.normalized();
      break;
  }
  return pose * p;
}

/// A capsule that contains a primitive: the segment from -half_axis to +half_axis (shape frame,
/// through the shape's origin) swollen by radius. For cheap lower bounds on distances.
struct BoundingCapsule {
  Eigen::Vector3d half_axis = Eigen::Vector3d::Zero();
  double radius_m = 0;
};

/// The tightest such capsule along the shape's own axes: a cylinder's axis, a box's longest edge
/// (radius the half diagonal of its cross-section), a sphere's centre.
inline BoundingCapsule bounding_capsule(const CollisionShape& shape) {
  BoundingCapsule c;
  const auto& z = shape.size;
  switch (shape.type) {
    case ShapeType::box: {
      int longest = 0;
      for (int i = 1; i < 3; ++i)
        if (z[static_cast<std::size_t>(i)] > z[static_cast<std::size_t>(longest)]) longest = i;
      c.half_axis(longest) = 0.5 * z[static_cast<std::size_t>(longest)];
      const double a = z[static_cast<std::size_t>((longest + 1) % 3)], b = z[static_cast<std::size_t>((longest + 2) % 3)];
      c.radius_m = 0.5 * std::hypot(a, b);
      break;
    }
    case ShapeType::cylinder:
      c.half_axis.z() = 0.5 * z[1];
      c.radius_m = z[0];
      break;
    case ShapeType::sphere:
      c.radius_m = z[0];
      break;
  }
  return c;
}

/// Closest points of segments [p0, p1] and [q0, q1] (Ericson, Real-Time Collision Detection 5.1.9).
inline double segment_distance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                               const Eigen::Vector3d& q1, Eigen::Vector3d& closest_p, Eigen::Vector3d& closest_q) {
  const Eigen::Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  constexpr double eps = 1e-18;
  double s = 0, t = 0;
  if (a <= eps && e <= eps) {
    s = t = 0;
  } else if (a <= eps) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= eps) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > eps ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  closest_p = p0 + s * d1;
  closest_q = q0 + t * d2;
  return (closest_p - closest_q).norm();
}

namespace internal {

// Witness points differ by the distance; below this their direction is not defined.
constexpr double k_min_witness_gap_m = 1e-12;

inline void set_normal(PairDistance& d, const Eigen::Vector3d& centre_a, const Eigen::Vector3d& centre_b) {
  const Eigen::Vector3d gap = d.point_b - d.point_a;
  if (gap.norm() > k_min_witness_gap_m) {
    d.normal = (d.distance_m >= 0 ? 1.0 : -1.0) * gap.normalized();
  } else {
    // Touching: the witness points coincide, fall back to the line between the centres.
    const Eigen::Vector3d c = centre_b - centre_a;
    d.normal = c.norm() > 0 ? Eigen::Vector3d(c.normalized()) : Eigen::Vector3d::UnitX();
  }
}

}  // namespace internal

/// Signed distance between two FCL geometries placed at pose_a and pose_b (root frame).
/// Separated shapes: FCL's closed forms (sphere pairs) or GJK (see DistanceSettings). Overlapping shapes: FCL's contact
/// query (box-box, MPR), whose depth and normal are robust where FCL 0.7's EPA is not; the
/// witness points are then the deepest points, contact point -+ depth / 2 along the normal.
inline PairDistance distance(const fcl::CollisionGeometryd& a, const Eigen::Isometry3d& pose_a,
                             const fcl::CollisionGeometryd& b, const Eigen::Isometry3d& pose_b,
                             const DistanceSettings& settings = {}) {
  PairDistance out;
  const bool curved = a.getNodeType() == fcl::GEOM_CYLINDER || b.getNodeType() == fcl::GEOM_CYLINDER;
  const fcl::DistanceRequestd request(true, false, 0, 0, settings.gjk_tolerance_m,
                                      curved ? fcl::GST_INDEP : fcl::GST_LIBCCD);
  fcl::DistanceResultd result;
  const double d = fcl::distance(&a, pose_a, &b, pose_b, request, result);
  if (d >= 0) {
    out.distance_m = d;
    out.point_a = result.nearest_points[0];
    out.point_b = result.nearest_points[1];
    internal::set_normal(out, pose_a.translation(), pose_b.translation());
    return out;
  }
  const fcl::CollisionRequestd contact_request(1, true);
  fcl::CollisionResultd contact;
  fcl::collide(&a, pose_a, &b, pose_b, contact_request, contact);
  if (!contact.isCollision()) {  // grazing: GJK saw contact within its tolerance, the contact test did not
    out.distance_m = 0;
    out.point_a = out.point_b = 0.5 * (pose_a.translation() + pose_b.translation());
    internal::set_normal(out, pose_a.translation(), pose_b.translation());
    return out;
  }
  const fcl::Contactd& c = contact.getContact(0);
  out.distance_m = -c.penetration_depth;
  out.normal = c.normal.normalized();  // FCL: from a to b
  out.point_a = c.pos + 0.5 * c.penetration_depth * out.normal;
  out.point_b = c.pos - 0.5 * c.penetration_depth * out.normal;
  return out;
}

/// Signed distance from a primitive at pose (a) to a table (b). The half-space is closed form:
/// the shape's lowest point along the normal against the table top.
inline PairDistance distance_to_table(const CollisionShape& shape, const fcl::CollisionGeometryd& geometry,
                                      const Eigen::Isometry3d& pose, const Table& table,
                                      const fcl::CollisionGeometryd* table_geometry,
                                      const DistanceSettings& settings = {}) {
  if (table.kind == Table::Kind::box) return distance(geometry, pose, *table_geometry, table.pose, settings);
  PairDistance out;
  out.point_a = support_point(shape, pose, -table.normal);
  out.distance_m = table.normal.dot(out.point_a) - table.height_m;
  out.point_b = out.point_a - out.distance_m * table.normal;
  out.normal = -table.normal;
  return out;
}

/// The table's FCL geometry (a box), or nullptr for a half-space.
inline std::shared_ptr<fcl::CollisionGeometryd> make_table_geometry(const Table& table) {
  if (table.kind == Table::Kind::halfspace) return nullptr;
  return std::make_shared<fcl::Boxd>(table.size_m(0), table.size_m(1), table.size_m(2));
}

/// Convenience (allocates FCL geometry): signed distance between two primitives at root-frame poses.
inline PairDistance distance(const CollisionShape& a, const Eigen::Isometry3d& pose_a, const CollisionShape& b,
                             const Eigen::Isometry3d& pose_b, const DistanceSettings& settings = {}) {
  return distance(*make_geometry(a), pose_a, *make_geometry(b), pose_b, settings);
}

}  // namespace hudor::collision
