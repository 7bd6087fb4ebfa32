// Collision-aware DampedLeastSquaresIk on the JACO + Allegro: FCL distances of the URDF's
// collision primitives (finger-finger, finger-palm, hand-arm, arm-arm, hand-table) as rows that
// keep a margin (hudor::collision::CollisionConstraintRows).

#include <catch2/catch.hpp>

#include "hudor/collision/self_collision.hpp"
#include "hudor/retarget/damped_least_squares_ik.hpp"
#include "hudor/robots/jaco_allegro.hpp"
#include "hudor/robots/hand_traits.hpp"
#include "ik_test_helpers.hpp"

using hudor::Configuration;
using hudor::robots::JacoAllegro;
namespace rt = hudor::retarget;
namespace hc = hudor::collision;

namespace {

constexpr double k_margin_m = 0.005;
using Rows = hc::CollisionConstraintRows<JacoAllegro, 8>;

hc::SelfCollisionModel<JacoAllegro> make_model() {
  hc::SelfCollisionOptions options = hc::SelfCollisionOptions::for_robot<JacoAllegro>();
  options.table = hc::Table::halfspace({0, 0, 1}, 0.0);  // the table the arm's base stands on
  return hc::SelfCollisionModel<JacoAllegro>(options);
}

}  // namespace

TEST_CASE("collision-aware DLS: solutions from nearby seeds have no FCL contact; without the term some do") {
  const auto model = make_model();
  hc::SelfCollisionData<JacoAllegro> data(model);
  const rt::DampedLeastSquaresIk<JacoAllegro, double, Rows> aware({}, Rows(model, k_margin_m));
  const rt::DampedLeastSquaresIk<JacoAllegro> plain;
  hudor::SplitMix64 rng(211);
  int samples = 0, contacts_aware = 0, contacts_plain = 0, converged = 0;
  while (samples < 150) {
    // Targets: fingertips of a random configuration with every pair at least the margin apart.
    const Configuration<JacoAllegro> q = hudor::random_configuration<JacoAllegro>(aware.bounds().lower, aware.bounds().upper, rng);
    hc::compute_distances(model, data, q);
    if (data.min_distance() < k_margin_m) continue;
    ++samples;
    const auto targets = JacoAllegro::tip_positions(q);
    const Configuration<JacoAllegro> seed = hudor::test::nearby_seed<JacoAllegro>(q, 0.3, rng);
    const auto a = aware.solve(targets, seed);
    const auto p = plain.solve(targets, seed);
    REQUIRE(hudor::test::within_limits<JacoAllegro>(a.q));
    hc::compute_distances(model, data, a.q, std::numeric_limits<double>::infinity());
    contacts_aware += data.in_collision(0.0);
    // Below the margin the clearance is FCL's distance; beyond it a capsule lower bound.
    if (data.min_distance() < k_margin_m) {
      CHECK(a.clearance_m == Approx(data.min_distance()).margin(1e-9));
    } else {
      CHECK(a.clearance_m <= data.min_distance() + 1e-9);
    }
    converged += a.status == rt::IkStatus::converged;
    hc::compute_distances(model, data, p.q, std::numeric_limits<double>::infinity());
    contacts_plain += data.in_collision(0.0);
  }
  INFO("contacts: aware " << contacts_aware << ", plain " << contacts_plain << ", aware converged " << converged);
  CHECK(contacts_aware == 0);
  CHECK(contacts_plain > 0);
  CHECK(converged >= samples * 95 / 100);
}

TEST_CASE("collision-aware DLS: a seed in contact is pushed out while the fingertips are reached") {
  const auto model = make_model();
  hc::SelfCollisionData<JacoAllegro> data(model);
  const rt::DampedLeastSquaresIk<JacoAllegro, double, Rows> aware({}, Rows(model, k_margin_m));
  hudor::SplitMix64 rng(223);
  int tried = 0, freed = 0;
  while (tried < 30) {
    const Configuration<JacoAllegro> q = hudor::random_configuration<JacoAllegro>(aware.bounds().lower, aware.bounds().upper, rng);
    hc::compute_distances(model, data, q);
    if (data.min_distance() < k_margin_m) continue;
    const Configuration<JacoAllegro> seed = hudor::test::nearby_seed<JacoAllegro>(q, 0.3, rng);
    hc::compute_distances(model, data, seed);
    if (!data.in_collision(0.0)) continue;
    ++tried;
    const auto a = aware.solve(JacoAllegro::tip_positions(q), seed);
    hc::compute_distances(model, data, a.q, std::numeric_limits<double>::infinity());
    freed += !data.in_collision(0.0) && a.residual_m <= 1e-3;
  }
  CHECK(freed >= tried * 9 / 10);
}
