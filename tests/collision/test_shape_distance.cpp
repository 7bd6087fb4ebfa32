// Distances between placed primitives (FCL and the closed-form table) against analytic values.

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <utility>
#include <vector>

#include "hudor/collision/shape_distance.hpp"

namespace {

using hudor::CollisionShape;
using hudor::ShapeType;
using namespace hudor::collision;

constexpr std::array<double, 9> k_identity{1, 0, 0, 0, 1, 0, 0, 0, 1};

CollisionShape box(double x, double y, double z) { return {ShapeType::box, 0, {x, y, z}, {0, 0, 0}, k_identity}; }
CollisionShape cylinder(double r, double l) { return {ShapeType::cylinder, 0, {r, l, 0}, {0, 0, 0}, k_identity}; }
CollisionShape sphere(double r) { return {ShapeType::sphere, 0, {r, 0, 0}, {0, 0, 0}, k_identity}; }

Eigen::Isometry3d at(double x, double y, double z, const Eigen::Matrix3d& r = Eigen::Matrix3d::Identity()) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = r;
  t.translation() << x, y, z;
  return t;
}

Eigen::Matrix3d rot(double angle, const Eigen::Vector3d& axis) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

// GJK on boxes and cylinders: within about 100 DistanceSettings::gjk_tolerance_m (1e-12 m).
constexpr double k_tol = 1e-8;

void check_witnesses(const PairDistance& d) {
  CHECK(std::abs((d.point_b - d.point_a).norm() - std::abs(d.distance_m)) < k_tol);
  CHECK(d.normal.norm() == Approx(1.0).epsilon(1e-12));
}

}  // namespace

TEST_CASE("sphere-sphere distance is the centre distance minus the radii", "[collision]") {
  const Eigen::Vector3d c(0.3, -0.1, 0.2);
  const PairDistance d = distance(sphere(0.05), at(0, 0, 0), sphere(0.02), at(c.x(), c.y(), c.z()));
  CHECK(d.distance_m == Approx(c.norm() - 0.07).margin(1e-12));
  CHECK((d.point_a - 0.05 * c.normalized()).norm() < 1e-9);
  CHECK((d.normal - c.normalized()).norm() < 1e-9);
  check_witnesses(d);
}

TEST_CASE("box-box distance between facing boxes is the gap between their faces", "[collision]") {
  const PairDistance d = distance(box(0.1, 0.2, 0.3), at(0, 0, 0), box(0.1, 0.1, 0.1), at(0.25, 0.02, -0.03));
  CHECK(d.distance_m == Approx(0.25 - 0.05 - 0.05).margin(k_tol));
  CHECK(d.point_a.x() == Approx(0.05).margin(k_tol));
  CHECK(d.point_b.x() == Approx(0.2).margin(k_tol));
  CHECK((d.normal - Eigen::Vector3d::UnitX()).norm() < 1e-6);
  check_witnesses(d);
}

TEST_CASE("sphere beside a box edge: distance from the centre to the edge minus the radius", "[collision]") {
  // Box half extents 0.05; sphere centre beyond the edge x = 0.05, y = 0.05.
  const PairDistance d = distance(box(0.1, 0.1, 0.1), at(0, 0, 0), sphere(0.01), at(0.08, 0.09, 0.0));
  CHECK(d.distance_m == Approx(std::hypot(0.03, 0.04) - 0.01).margin(1e-12));
  CHECK((d.point_a - Eigen::Vector3d(0.05, 0.05, 0)).norm() < 1e-9);
  check_witnesses(d);
}

TEST_CASE("cylinder lying above a box: the gap is the height minus radius and half height", "[collision]") {
  // Cylinder axis along x (rotated about y), radius 0.02, 0.05 above the box top at z = 0.05.
  const PairDistance d = distance(box(0.2, 0.2, 0.1), at(0, 0, 0), cylinder(0.02, 0.3),
                                  at(0.01, 0.02, 0.05 + 0.05 + 0.02, rot(std::numbers::pi / 2, Eigen::Vector3d::UnitY())));
  CHECK(d.distance_m == Approx(0.05).margin(k_tol));
  CHECK(d.point_a.z() == Approx(0.05).margin(k_tol));
  check_witnesses(d);
}

TEST_CASE("crossed cylinders: the gap is the axis distance minus both radii", "[collision]") {
  const PairDistance d = distance(cylinder(0.01, 0.2), at(0, 0, 0, rot(std::numbers::pi / 2, Eigen::Vector3d::UnitY())),
                                  cylinder(0.015, 0.2), at(0, 0, 0.1, rot(std::numbers::pi / 2, Eigen::Vector3d::UnitX())));
  CHECK(d.distance_m == Approx(0.1 - 0.025).margin(k_tol));
  // GJK's witness points on curved surfaces converge more slowly than its distance.
  CHECK((d.point_a - Eigen::Vector3d(0, 0, 0.01)).norm() < 1e-4);
  check_witnesses(d);
}

TEST_CASE("overlapping shapes give minus the penetration depth", "[collision]") {
  const PairDistance boxes = distance(box(0.1, 0.1, 0.1), at(0, 0, 0), box(0.1, 0.1, 0.1), at(0.08, 0, 0));
  CHECK(boxes.distance_m == Approx(-0.02).margin(1e-9));
  CHECK((boxes.normal - Eigen::Vector3d::UnitX()).norm() < 1e-6);  // still a towards b
  check_witnesses(boxes);
  const PairDistance spheres = distance(sphere(0.05), at(0, 0, 0), sphere(0.05), at(0, 0.07, 0));
  CHECK(spheres.distance_m == Approx(-0.03).margin(1e-12));
  CHECK((spheres.normal - Eigen::Vector3d::UnitY()).norm() < 1e-12);
  CHECK((spheres.point_a - Eigen::Vector3d(0, 0.05, 0)).norm() < 1e-12);  // a's deepest point in b
  // A cylinder pushed 0.01 m into a box side.
  const PairDistance side = distance(box(0.1, 0.1, 0.1), at(0, 0, 0), cylinder(0.02, 0.1), at(0.06, 0, 0));
  CHECK(side.distance_m == Approx(-0.01).margin(1e-6));
  CHECK((side.normal - Eigen::Vector3d::UnitX()).norm() < 1e-5);
}

TEST_CASE("table half-space distance is the height of the shape's lowest point", "[collision]") {
  const Table table = Table::halfspace({0, 0, 2}, 0.2);  // z <= 0.1, normal normalised
  CHECK(table.height_m == Approx(0.1));
  const CollisionShape s = sphere(0.02);
  const fcl::Sphered gs(0.02);
  const PairDistance ds = distance_to_table(s, gs, at(0.3, 0.1, 0.5), table, nullptr);
  CHECK(ds.distance_m == Approx(0.5 - 0.02 - 0.1).margin(1e-15));
  CHECK((ds.point_b - Eigen::Vector3d(0.3, 0.1, 0.1)).norm() < 1e-15);

  // A cube turned 45 deg about x and y: its lowest corner is centre - (half diagonal along z).
  const CollisionShape b = box(0.1, 0.1, 0.1);
  const fcl::Boxd gb(0.1, 0.1, 0.1);
  const Eigen::Matrix3d r = rot(0.3, Eigen::Vector3d::UnitX()) * rot(0.4, Eigen::Vector3d::UnitY());
  const PairDistance db = distance_to_table(b, gb, at(0, 0, 0.4, r), table, nullptr);
  const double lowest = 0.05 * r.row(2).cwiseAbs().sum();
  CHECK(db.distance_m == Approx(0.4 - lowest - 0.1).margin(1e-15));

  // A cylinder tilted by t: lowest point is half length cos t + radius sin t below its centre.
  const CollisionShape c = cylinder(0.02, 0.1);
  const fcl::Cylinderd gc(0.02, 0.1);
  const double t = 0.6;
  const PairDistance dc = distance_to_table(c, gc, at(0, 0, 0.3, rot(t, Eigen::Vector3d::UnitX())), table, nullptr);
  CHECK(dc.distance_m == Approx(0.3 - 0.05 * std::cos(t) - 0.02 * std::sin(t) - 0.1).margin(1e-15));
  CHECK((dc.normal + Eigen::Vector3d::UnitZ()).norm() < 1e-15);
}

TEST_CASE("table box distance equals the half-space distance above its top face", "[collision]") {
  const Table top = Table::box(at(0, 0, -0.5), {2, 2, 1});  // top face z = 0
  const Table half = Table::halfspace({0, 0, 1}, 0);
  const CollisionShape c = cylinder(0.02, 0.1);
  const auto gc = make_geometry(c);
  const auto gt = make_table_geometry(top);
  const Eigen::Isometry3d pose = at(0.1, -0.2, 0.2, rot(0.7, Eigen::Vector3d(1, 1, 0)));
  CHECK(distance_to_table(c, *gc, pose, top, gt.get()).distance_m ==
        Approx(distance_to_table(c, *gc, pose, half, nullptr).distance_m).margin(k_tol));
}

TEST_CASE("degenerate shapes and tables are rejected with the offending value", "[collision]") {
  CHECK_THROWS_WITH(make_geometry(box(0.1, 0, 0.1)), Catch::Contains("size[1] = 0"));
  CHECK_THROWS_WITH(make_geometry(sphere(std::nan(""))), Catch::Contains("size[0] = nan"));
  CHECK_THROWS_AS(Table::halfspace({0, 0, 0}, 0), CollisionError);
  CHECK_THROWS_WITH(Table::box(Eigen::Isometry3d::Identity(), {1, -1, 1}), Catch::Contains("must be positive"));
}

TEST_CASE("each pair type gets the better of FCL's two GJK solvers", "[collision]") {
  // Both solvers return the distance between two points on the shapes, an upper bound of the
  // true distance: the smaller one is the better. 2,000 random poses per pair type.
  const CollisionShape b1 = box(0.0196, 0.0275, 0.054), b2 = box(0.0196, 0.0275, 0.0384);
  const CollisionShape c1 = cylinder(0.0259, 0.074), c2 = cylinder(0.01, 0.06);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  auto random_pose = [&](double spread) {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
    t.translation() << spread * u(rng), spread * u(rng), spread * u(rng);
    return t;
  };
  for (const auto& [a, b] : std::vector<std::pair<CollisionShape, CollisionShape>>{{b1, b2}, {b1, c1}, {c1, c2}}) {
    const auto ga = make_geometry(a), gb = make_geometry(b);
    double worst = 0;
    for (int i = 0; i < 2000; ++i) {
      const Eigen::Isometry3d ta = random_pose(0), tb = random_pose(0.06);
      double best = std::numeric_limits<double>::infinity();
      for (const auto solver : {fcl::GST_LIBCCD, fcl::GST_INDEP}) {
        fcl::DistanceResultd r;
        best = std::min(best, fcl::distance(ga.get(), ta, gb.get(), tb,
                                            fcl::DistanceRequestd(true, false, 0, 0, 1e-12, solver), r));
      }
      if (best < 0) continue;
      worst = std::max(worst, distance(*ga, ta, *gb, tb).distance_m - best);
    }
    INFO("shape types " << static_cast<int>(a.type) << ", " << static_cast<int>(b.type));
    CHECK(worst < 1e-9);
  }
}
