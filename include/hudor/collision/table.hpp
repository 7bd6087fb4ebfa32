#pragma once
// The table the hand must not go through, in the robot's root frame: a half-space (its top
// surface, infinite) or a box.

#include <cmath>
#include <sstream>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "hudor/collision/error.hpp"

namespace hudor::collision {

struct Table {
  enum class Kind { halfspace, box };
  Kind kind = Kind::halfspace;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< half-space: unit normal out of the table (up)
  double height_m = 0;                                ///< half-space: the solid is normal . x <= height_m
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  ///< box: centre and orientation
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();        ///< box: full extents

  /// The solid {x : normal . x <= height_m}; normal need not be unit, it is normalised.
  static Table halfspace(const Eigen::Vector3d& normal, double height_m) {
    const double n = normal.norm();
    if (!(n > 0) || !std::isfinite(n) || !std::isfinite(height_m)) {
      std::ostringstream s;
      s << "table half-space: normal (" << normal.transpose() << ") must be finite and non-zero, height "
        << height_m << " finite";
      throw CollisionError(s.str());
    }
    Table t;
    t.kind = Kind::halfspace;
    t.normal = normal / n;
    t.height_m = height_m / n;
    return t;
  }

  /// A box of full extents size_m centred at pose.
  static Table box(const Eigen::Isometry3d& pose, const Eigen::Vector3d& size_m) {
    if (!(size_m.array() > 0).all() || !size_m.allFinite() || !pose.matrix().allFinite()) {
      std::ostringstream s;
      s << "table box: size (" << size_m.transpose() << ") must be positive and finite";
      throw CollisionError(s.str());
    }
    Table t;
    t.kind = Kind::box;
    t.pose = pose;
    t.size_m = size_m;
    return t;
  }
};

}  // namespace hudor::collision
