// retarget::TableClearanceIk: fingertip targets near a table reached with the hand's other links
// kept above it, and SelfCollisionOptions::table_exempt_links, on the JACO + Allegro.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "hudor/retarget/table_clearance_ik.hpp"
#include "hudor/robots/jaco_allegro.hpp"
#include "hudor/robots/hand_traits.hpp"
#include "ik_test_helpers.hpp"

using hudor::Configuration;
using hudor::robots::JacoAllegro;
namespace rt = hudor::retarget;
namespace hc = hudor::collision;

namespace {

int link_index(const std::string& name) { return hc::SelfCollisionModel<JacoAllegro>::link_index(name); }

// The lowest point of a URDF collision primitive (world z), from its corners, its disc rims or its
// centre: written from the primitives alone, not with the collision module's support functions.
double lowest_z(const hudor::CollisionShape& shape, const Eigen::Isometry3d& link_pose) {
  const Eigen::Matrix3d r_shape = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(shape.rotation.data());
  const Eigen::Matrix3d r = link_pose.linear() * r_shape;
  const Eigen::Vector3d c = link_pose * Eigen::Vector3d(shape.xyz[0], shape.xyz[1], shape.xyz[2]);
  switch (shape.type) {
    case hudor::ShapeType::sphere:
      return c.z() - shape.size[0];
    case hudor::ShapeType::box: {
      double low = std::numeric_limits<double>::infinity();
      for (int corner = 0; corner < 8; ++corner) {
        const Eigen::Vector3d local(((corner & 1) ? 0.5 : -0.5) * shape.size[0], ((corner & 2) ? 0.5 : -0.5) * shape.size[1],
                                    ((corner & 4) ? 0.5 : -0.5) * shape.size[2]);
        low = std::min(low, (c + r * local).z());
      }
      return low;
    }
    case hudor::ShapeType::cylinder: {
      // A disc of radius a with unit normal n reaches a * sqrt(1 - n_z^2) below its centre.
      const Eigen::Vector3d axis = r.col(2);
      const double drop = shape.size[0] * std::sqrt(std::max(0.0, 1.0 - axis.z() * axis.z()));
      const double half = 0.5 * shape.size[1];
      return std::min((c + half * axis).z(), (c - half * axis).z()) - drop;
    }
  }
  return std::numeric_limits<double>::quiet_NaN();
}

bool on_fingertip_body(int link) {
  for (const auto& tip : JacoAllegro::tip_names) {
    const int t = link_index(std::string(tip));
    if (link == t || link == JacoAllegro::link_parents[static_cast<std::size_t>(t)]) return true;
  }
  return false;
}

// The lowest point over the hand's shapes (those below the palm), split into the fingertips'
// bodies (tip spheres and distal links) and the rest.
struct HandLowest {
  double tips = std::numeric_limits<double>::infinity();
  double others = std::numeric_limits<double>::infinity();
};

HandLowest hand_lowest(const hc::SelfCollisionModel<JacoAllegro>& model, const Configuration<JacoAllegro>& q) {
  std::array<Eigen::Isometry3d, JacoAllegro::num_links> poses;
  JacoAllegro::link_poses(q, poses);
  HandLowest out;
  for (const hudor::CollisionShape& shape : JacoAllegro::collision_shapes) {
    if (model.finger_of_link(shape.link) == -2) continue;  // the arm
    double& lowest = on_fingertip_body(shape.link) ? out.tips : out.others;
    lowest = std::min(lowest, lowest_z(shape, poses[static_cast<std::size_t>(shape.link)]));
  }
  return out;
}

}  // namespace

TEST_CASE("table_exempt_links removes the table pairs of the link's whole rigid body, and names an unknown link") {
  hc::SelfCollisionOptions options = hc::SelfCollisionOptions::for_robot<JacoAllegro>();
  options.table = hc::Table::halfspace({0, 0, 1}, 0.0);
  const hc::SelfCollisionModel<JacoAllegro> all(options);
  options.table_exempt_links = {"index_tip"};
  const hc::SelfCollisionModel<JacoAllegro> exempt(options);
  const auto table_links = [](const hc::SelfCollisionModel<JacoAllegro>& model) {
    std::vector<int> links;
    for (const hc::CollisionPair& p : model.pairs())
      if (p.kind == hc::PairKind::hand_table) links.push_back(p.link_a);
    return links;
  };
  const auto has = [](const std::vector<int>& v, int x) { return std::find(v.begin(), v.end(), x) != v.end(); };
  const std::vector<int> before = table_links(all), after = table_links(exempt);
  // index_tip is fixed to allegro_link_3 (the index's distal link): both go, the medial link stays.
  REQUIRE(has(before, link_index("index_tip")));
  REQUIRE(has(before, link_index("allegro_link_3")));
  CHECK_FALSE(has(after, link_index("index_tip")));
  CHECK_FALSE(has(after, link_index("allegro_link_3")));
  CHECK(has(after, link_index("allegro_link_2")));
  CHECK(has(after, link_index("middle_tip")));
  CHECK(before.size() == after.size() + 2);
  // Self pairs are untouched.
  CHECK(all.pairs().size() - before.size() == exempt.pairs().size() - after.size());

  options.table_exempt_links = {"index_fingertip"};
  CHECK_THROWS_WITH(hc::SelfCollisionModel<JacoAllegro>(options),
                    Catch::Contains("table_exempt_links") && Catch::Contains("'index_fingertip'"));
}

TEST_CASE("TableClearanceIk reports the clearance of the hand's links but the fingertips' bodies, as their primitives give it") {
  const double height = 0.05;
  const rt::TableClearanceIk<JacoAllegro> ik(hc::Table::halfspace({0, 0, 1}, height));
  hudor::SplitMix64 rng(401);
  for (int i = 0; i < 50; ++i) {
    const Configuration<JacoAllegro> q = hudor::random_configuration<JacoAllegro>(ik.bounds().lower, ik.bounds().upper, rng);
    const HandLowest low = hand_lowest(ik.model(), q);
    CHECK(ik.clearance_m(q) == Approx(low.others - height).margin(1e-9));
  }
}

TEST_CASE("TableClearanceIk reaches fingertip targets near the table with the other links above it; the tip-only IK goes through") {
  // Targets: the tips of random configurations, with a table put just below them: 3 mm under
  // the lowest fingertip body and at least the margin under every other link of the hand, so a
  // solution with clearance exists (the configuration itself).
  constexpr double margin = 0.005;
  hudor::SplitMix64 rng(409);
  const rt::DampedLeastSquaresIk<JacoAllegro> plain;
  int samples = 0, aware_ok = 0, aware_converged = 0, plain_under = 0;
  double worst_aware_clearance = std::numeric_limits<double>::infinity();
  const rt::TableClearanceIk<JacoAllegro> probe(hc::Table::halfspace({0, 0, 1}, 0.0));
  while (samples < 60) {
    const Configuration<JacoAllegro> q = hudor::random_configuration<JacoAllegro>(probe.bounds().lower, probe.bounds().upper, rng);
    const HandLowest low = hand_lowest(probe.model(), q);
    // Only hands whose fingertips are their lowest part (pointing at the table), by 1 cm or more.
    if (!(low.tips + 0.01 < low.others)) continue;
    ++samples;
    const double height = std::min(low.tips - 0.003, low.others - margin);
    rt::TableClearanceOptions options;
    options.margin_m = margin;
    const rt::TableClearanceIk<JacoAllegro> ik(hc::Table::halfspace({0, 0, 1}, height), options);
    const Configuration<JacoAllegro> seed = hudor::test::nearby_seed<JacoAllegro>(q, 0.3, rng);
    const auto targets = JacoAllegro::tip_positions(q);
    const auto a = ik.solve(targets, seed);
    const auto p = plain.solve(targets, seed);
    REQUIRE(hudor::test::within_limits<JacoAllegro>(a.q));
    const double clearance = ik.clearance_m(a.q);
    CHECK(a.clearance_m == Approx(clearance).margin(1e-9));
    worst_aware_clearance = std::min(worst_aware_clearance, clearance);
    aware_ok += clearance >= 0 && a.residual_m <= 1e-3;
    aware_converged += a.status == rt::IkStatus::converged;
    plain_under += ik.clearance_m(p.q) < 0;
  }
  INFO("of " << samples << ": aware within 1 mm and above the table " << aware_ok << ", converged " << aware_converged
             << "; plain with a link under the table " << plain_under << "; worst aware clearance " << worst_aware_clearance);
  CHECK(aware_ok >= samples * 9 / 10);
  CHECK(worst_aware_clearance > -0.002);
  CHECK(plain_under > 0);
}

TEST_CASE("TableClearanceIk refuses a negative or non-finite margin") {
  rt::TableClearanceOptions options;
  options.margin_m = -0.001;
  CHECK_THROWS_WITH(rt::TableClearanceIk<JacoAllegro>(hc::Table::halfspace({0, 0, 1}, 0.0), options),
                    Catch::Contains("margin_m") && Catch::Contains("-0.001"));
  options.margin_m = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(rt::TableClearanceIk<JacoAllegro>(hc::Table::halfspace({0, 0, 1}, 0.0), options), Catch::Contains("margin_m"));
}
