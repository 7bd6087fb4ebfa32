// The gripper's collision primitives through hudor::collision (FCL): link 6 is the palm, each
// finger one rigid body, and the fingertip IK with the table rows keeps the hand body out of a table.

#include <catch2/catch.hpp>

#include <iostream>
#include <string>

#include "hudor/retarget/table_clearance_ik.hpp"
#include "hudor/robots/kinova_j2n6s300_gripper.hpp"
#include "hudor/robots/hand_traits.hpp"
#include "ik_test_helpers.hpp"

using hudor::Configuration;
using Gripper = hudor::robots::KinovaJ2n6s300Gripper;
namespace rt = hudor::retarget;
namespace hc = hudor::collision;

namespace {

hc::SelfCollisionOptions gripper_options() {
  hc::SelfCollisionOptions o = hc::SelfCollisionOptions::for_robot<Gripper>();  // HandTraits: link 6 is the palm
  CHECK(o.palm_link == "j2n6s300_link_6");
  CHECK(o.excluded_link_pairs.empty());
  return o;
}

int link(const std::string& name) { return hc::SelfCollisionModel<Gripper>::link_index(name); }

}  // namespace

TEST_CASE("gripper collision model: link 6 is the palm, the three fingers are one rigid body each") {
  const hc::SelfCollisionModel<Gripper> model(gripper_options());
  CHECK(model.num_fingers() == 3);
  CHECK(model.finger_of_link(link("j2n6s300_link_6")) == -1);
  CHECK(model.finger_of_link(link("j2n6s300_link_5")) == -2);
  for (int f = 1; f <= 3; ++f) {
    const std::string n = std::to_string(f);
    const int proximal = link("j2n6s300_link_finger_" + n);
    CHECK(model.finger_of_link(proximal) >= 0);
    CHECK(model.body_of_link(link("j2n6s300_link_finger_tip_" + n)) == model.body_of_link(proximal));
    CHECK(model.body_of_link(link("j2n6s300_fingertip_" + n)) == model.body_of_link(proximal));
  }
}

TEST_CASE("gripper: with the fingers open nothing touches; closed fully, the opposing fingers cross") {
  const hc::SelfCollisionModel<Gripper> model(gripper_options());
  hc::SelfCollisionData<Gripper> data(model);
  Configuration<Gripper> q = hudor::mid_limits<Gripper>();
  q.tail<3>().setZero();
  hc::compute_distances(model, data, q, std::numeric_limits<double>::infinity());
  const double open_m = data.min_distance();
  q.tail<3>().setConstant(1.51);
  hc::compute_distances(model, data, q, std::numeric_limits<double>::infinity());
  const double closed_m = data.min_distance();
  std::cout << "gripper: smallest pair distance " << open_m << " m with the fingers open, " << closed_m
            << " m closed (the model has no finger stops)\n";
  CHECK(open_m > 0.01);
  CHECK(closed_m < 0.0);
}

TEST_CASE("fingertip IK with the table rows on the gripper: tips pressed into the table, the hand body kept out of it") {
  // The pieces retarget::TableClearanceIk composes: hand-table pairs only, the fingers exempt.
  Configuration<Gripper> q;
  q << 0.0, 3.5, 1.8, 0.0, 1.3, 0.0, 0.7, 0.7, 0.7;  // the tool axis 28 deg off straight down, 0.44 m up
  const auto tips = Gripper::tip_positions(q);
  const double table_z = tips.row(2).minCoeff();  // the lowest tip touches the table
  hc::SelfCollisionOptions o = gripper_options();
  o.table = hc::Table::halfspace({0, 0, 1}, table_z);
  o.check = {false, false, false, false, true};
  for (const auto& tip : Gripper::tip_names) o.table_exempt_links.emplace_back(tip);
  const hc::SelfCollisionModel<Gripper> model(o);
  REQUIRE(model.pairs().size() == 1);  // link 6's cylinder against the table
  const double margin_m = 0.005;
  const rt::DampedLeastSquaresIk<Gripper, double, hc::CollisionConstraintRows<Gripper, 8>> ik(
      {}, hc::CollisionConstraintRows<Gripper, 8>(model, margin_m));
  const rt::DampedLeastSquaresIk<Gripper> tips_only;
  hc::SelfCollisionData<Gripper> data(model);
  auto clearance = [&](const Configuration<Gripper>& x) {
    hc::compute_distances(model, data, x, std::numeric_limits<double>::infinity());
    return data.min_distance();
  };
  hudor::SplitMix64 rng(301);
  double lowest_m = std::numeric_limits<double>::infinity(), lowest_tips_only_m = lowest_m;
  const int samples = 50;
  for (int i = 0; i < samples; ++i) {
    // The tips moved up to 2 cm sideways and 7 cm down, through the table top: reaching them
    // takes link 6 below it.
    auto targets = tips;
    targets.colwise() += Eigen::Vector3d(rng.uniform(-0.02, 0.02), rng.uniform(-0.02, 0.02), -0.07);
    const auto seed = hudor::test::nearby_seed<Gripper>(q, 0.1, rng);
    const auto r = ik.solve(targets, seed);
    REQUIRE(hudor::test::within_limits<Gripper>(r.q));
    lowest_m = std::min(lowest_m, clearance(r.q));
    lowest_tips_only_m = std::min(lowest_tips_only_m, clearance(tips_only.solve(targets, seed).q));
  }
  std::cout << "gripper, tips 7 cm below their table contact: link 6 at least " << lowest_m
            << " m above the table with the table rows, " << lowest_tips_only_m << " m without\n";
  // Measured: 2.3 mm with the rows (the 5 mm margin is a soft goal: deeper targets pull link 6
  // in, 2 mm at 8 cm), -2.5 mm without.
  CHECK(lowest_tips_only_m < 0.0);  // the case is a real one
  CHECK(lowest_m >= 0.0);
}
