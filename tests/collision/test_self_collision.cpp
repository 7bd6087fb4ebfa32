// SelfCollisionModel / SelfCollisionData on a hand-written toy hand (toy_hand.hpp): which pairs
// are checked, contact detection, and distance gradients against finite differences.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <set>
#include <string>
#include <utility>

#include "hudor/collision/self_collision.hpp"
#include "toy_hand.hpp"

namespace {

using namespace hudor::collision;
using hudor::test::ToyHand;
using hudor::test::ToyHandNoAxes;
using hudor::test::ToyHandPosesOnly;
using Q = Eigen::Matrix<double, ToyHand::dof, 1>;

SelfCollisionOptions toy_options() {
  SelfCollisionOptions o = SelfCollisionOptions::without_hand();
  o.palm_link = "palm";
  return o;
}

template <class Robot>
std::set<std::pair<std::string, std::string>> checked_link_pairs(const SelfCollisionModel<Robot>& model) {
  std::set<std::pair<std::string, std::string>> out;
  for (const CollisionPair& p : model.pairs()) {
    if (p.link_b < 0) continue;
    std::string a(Robot::link_names[static_cast<std::size_t>(p.link_a)]);
    std::string b(Robot::link_names[static_cast<std::size_t>(p.link_b)]);
    if (b < a) std::swap(a, b);
    out.emplace(a, b);
  }
  return out;
}

// Random configurations at which every pair is at least min_gap_m apart (witnesses well defined).
template <class Model>
std::vector<Q> separated_configurations(const Model& model, int count, double min_gap_m, unsigned seed) {
  SelfCollisionData<ToyHand> data(model);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> angle(-0.8, 0.8), slide(0.0, 0.03);
  std::vector<Q> out;
  while (static_cast<int>(out.size()) < count) {
    Q q;
    for (int j = 0; j < ToyHand::dof; ++j) q(j) = j == 4 ? slide(rng) : angle(rng);
    compute_distances(model, data, q);
    if (data.min_distance() > min_gap_m) out.push_back(q);
  }
  return out;
}

}  // namespace

TEST_CASE("pairs adjacent in the tree or joined by fixed joints are not checked", "[collision]") {
  const SelfCollisionModel<ToyHand> model(toy_options());
  const auto pairs = checked_link_pairs(model);
  // Parent-child bodies.
  for (const auto& [a, b] : std::vector<std::pair<std::string, std::string>>{
           {"arm", "base"}, {"arm", "palm"}, {"finger_a", "palm"}, {"palm", "tip_a"}, {"finger_b", "palm"},
           {"palm", "tip_b"}, {"finger_c", "palm"}, {"distal_c", "finger_c"}, {"finger_a", "tip_a"},
           {"finger_b", "tip_b"}})
    CHECK(pairs.count({a, b}) == 0);
  // Everything else, e.g. grandparent-grandchild and across fingers.
  for (const auto& [a, b] : std::vector<std::pair<std::string, std::string>>{
           {"base", "palm"}, {"arm", "finger_a"}, {"distal_c", "palm"}, {"finger_a", "finger_b"},
           {"tip_a", "tip_b"}, {"distal_c", "tip_a"}, {"finger_c", "tip_b"}})
    CHECK(pairs.count({a, b}) == 1);
  // 9 shapes on 7 bodies: 36 shape pairs, minus 2 within a body, minus 8 between parent and child.
  CHECK(model.pairs().size() == 36 - 2 - 8);
  CHECK(model.body_of_link(4) == model.body_of_link(3));
  CHECK(model.body_of_link(6) == model.body_of_link(5));
}

TEST_CASE("bodies and their joints are found from link poses alone", "[collision]") {
  const SelfCollisionModel<ToyHand> with_frames(toy_options());
  const SelfCollisionModel<ToyHandPosesOnly> poses_only(toy_options());
  CHECK(checked_link_pairs(with_frames) == checked_link_pairs(poses_only));
  for (int k = 0; k < ToyHand::num_links; ++k) {
    CHECK(with_frames.body_of_link(k) == poses_only.body_of_link(k));
    for (int j = 0; j < ToyHand::dof; ++j) CHECK(with_frames.moves(j, k) == poses_only.moves(j, k));
  }
}

TEST_CASE("joint axes identified from link poses equal the model's axes", "[collision]") {
  const SelfCollisionModel<ToyHand> given(toy_options());
  const SelfCollisionModel<ToyHandNoAxes> identified(toy_options());
  for (int j = 0; j < ToyHand::dof; ++j) CHECK((given.joint_axis(j) - identified.joint_axis(j)).norm() < 1e-12);
  SelfCollisionData<ToyHand> a(given);
  SelfCollisionData<ToyHandNoAxes> b(identified);
  const Q q = (Q() << 0.3, -0.4, 0.5, -0.6, 0.01, 0.7).finished();
  compute_link_jacobians(given, a, q);
  compute_link_jacobians(identified, b, q);
  for (int k = 0; k < ToyHand::num_links; ++k)
    CHECK((a.link_jacobians[static_cast<std::size_t>(k)] - b.link_jacobians[static_cast<std::size_t>(k)])
              .cwiseAbs()
              .maxCoeff() < 1e-12);
}

TEST_CASE("pairs are classed finger-finger, finger-palm, hand-arm, arm-arm and hand-table", "[collision]") {
  SelfCollisionOptions o = toy_options();
  o.table = Table::halfspace({0, 0, 1}, 0.0);
  const SelfCollisionModel<ToyHand> model(o);
  CHECK(model.num_fingers() == 3);
  CHECK(model.finger_of_link(2) == -1);
  CHECK(model.finger_of_link(4) == model.finger_of_link(3));
  CHECK(model.finger_of_link(8) == model.finger_of_link(7));
  CHECK(model.finger_of_link(0) == -2);
  auto kind_of = [&](std::string_view a, std::string_view b) {
    for (const CollisionPair& p : model.pairs()) {
      if (p.link_b < 0) continue;
      const auto na = ToyHand::link_names[static_cast<std::size_t>(p.link_a)];
      const auto nb = ToyHand::link_names[static_cast<std::size_t>(p.link_b)];
      if ((na == a && nb == b) || (na == b && nb == a)) return std::string(to_string(p.kind));
    }
    return std::string("none");
  };
  CHECK(kind_of("tip_a", "tip_b") == "finger-finger");
  CHECK(kind_of("distal_c", "palm") == "finger-palm");
  CHECK(kind_of("arm", "tip_a") == "hand-arm");
  CHECK(kind_of("base", "palm") == "hand-arm");
  // Hand shapes (palm and 6 finger shapes) meet the table; base and arm do not.
  const auto table_pairs = std::count_if(model.pairs().begin(), model.pairs().end(),
                                         [](const CollisionPair& p) { return p.kind == PairKind::hand_table; });
  CHECK(table_pairs == 7);

  SelfCollisionOptions only_fingers = o;
  only_fingers.check = {true, false, false, false, false};
  const SelfCollisionModel<ToyHand> fingers_model(only_fingers);
  CHECK_FALSE(fingers_model.pairs().empty());
  for (const CollisionPair& p : fingers_model.pairs()) CHECK(p.kind == PairKind::finger_finger);
}

TEST_CASE("an arm-only robot has arm-arm pairs and all but the base meet the table", "[collision]") {
  SelfCollisionOptions o = SelfCollisionOptions::without_hand();
  o.table = Table::halfspace({0, 0, 1}, 0.0);
  const SelfCollisionModel<ToyHand> model(o);
  for (const CollisionPair& p : model.pairs()) CHECK((p.kind == PairKind::arm_arm || p.kind == PairKind::hand_table));
  const auto table_pairs = std::count_if(model.pairs().begin(), model.pairs().end(),
                                         [](const CollisionPair& p) { return p.kind == PairKind::hand_table; });
  CHECK(table_pairs == 8);
}

TEST_CASE("distances at the rest pose equal the analytic gaps of the toy hand", "[collision]") {
  const SelfCollisionModel<ToyHand> model(toy_options());
  SelfCollisionData<ToyHand> data(model);
  compute_distances(model, data, Q::Zero());
  auto distance_of = [&](std::string_view a, std::string_view b) {
    for (std::size_t i = 0; i < model.pairs().size(); ++i) {
      const CollisionPair& p = model.pairs()[i];
      const auto na = ToyHand::link_names[static_cast<std::size_t>(p.link_a)];
      const auto nb = ToyHand::link_names[static_cast<std::size_t>(p.link_b < 0 ? 0 : p.link_b)];
      if (na == a && nb == b) return data.distances[i].distance_m;
    }
    FAIL("no pair " << a << " " << b);
    return 0.0;
  };
  CHECK(distance_of("tip_a", "tip_b") == Approx(0.06 - 0.024).margin(1e-12));
  CHECK(distance_of("finger_a", "finger_c") == Approx(std::hypot(0.01, 0.02)).margin(1e-8));
  CHECK(distance_of("palm", "distal_c") == Approx(0.02).margin(1e-8));
  CHECK(distance_of("finger_a", "finger_b") == Approx(0.04).margin(1e-8));
  CHECK(data.min_distance() == Approx(0.02).margin(1e-8));
  CHECK_FALSE(data.in_collision());
  CHECK(data.in_collision(0.021));
}

TEST_CASE("a finger folded into its neighbour is detected as a contact", "[collision]") {
  const SelfCollisionModel<ToyHand> model(toy_options());
  SelfCollisionData<ToyHand> data(model);
  Q q = Q::Zero();
  q(2) = -std::numbers::pi / 2;  // finger_a lies along -x through finger_b
  compute_distances(model, data, q);
  CHECK(data.in_collision());
  const CollisionPair& worst = model.pairs()[static_cast<std::size_t>(data.closest_pair)];
  CHECK(worst.kind == PairKind::finger_finger);
  CHECK(data.min_distance() < -0.005);
}

TEST_CASE("the hand below the table top is detected, the base on it is not checked", "[collision]") {
  SelfCollisionOptions o = toy_options();
  o.table = Table::halfspace({0, 0, 1}, 0.45);  // table top between the palm (z 0.4) and the tips
  const SelfCollisionModel<ToyHand> model(o);
  SelfCollisionData<ToyHand> data(model);
  compute_distances(model, data, Q::Zero());
  CHECK(data.in_collision());
  CHECK(model.pairs()[static_cast<std::size_t>(data.closest_pair)].kind == PairKind::hand_table);
  CHECK(data.min_distance() == Approx(0.4 - 0.45).margin(1e-12));  // the palm's underside
}

TEST_CASE("distance gradients match central finite differences", "[collision]") {
  SelfCollisionOptions o = toy_options();
  o.table = Table::halfspace(Eigen::Vector3d(0.1, 0.2, 1.0), 0.2);
  const SelfCollisionModel<ToyHand> model(o);
  SelfCollisionData<ToyHand> data(model), probe(model);
  constexpr double h = 1e-5;
  double worst_flat = 0, worst_curved = 0;  // pairs without / with a cylinder
  auto has_cylinder = [&](const CollisionPair& p) {
    auto is_cyl = [](int s) { return s >= 0 && ToyHand::collision_shapes[static_cast<std::size_t>(s)].type == hudor::ShapeType::cylinder; };
    return is_cyl(p.shape_a) || is_cyl(p.shape_b);
  };
  for (const Q& q : separated_configurations(model, 50, 2e-3, 7)) {
    compute_distance_jacobians(model, data, q);
    for (int j = 0; j < ToyHand::dof; ++j) {
      Q qp = q, qm = q;
      qp(j) += h;
      qm(j) -= h;
      compute_distances(model, probe, qp);
      const auto plus = probe.distances;
      compute_distances(model, probe, qm);
      for (std::size_t i = 0; i < model.pairs().size(); ++i) {
        const double fd = (plus[i].distance_m - probe.distances[i].distance_m) / (2 * h);
        const double error = std::abs(fd - data.distance_jacobians(static_cast<Eigen::Index>(i), j));
        double& worst = has_cylinder(model.pairs()[i]) ? worst_curved : worst_flat;
        worst = std::max(worst, error);
      }
    }
  }
  INFO("worst |analytic - finite difference|: " << worst_flat << " m/rad (boxes, spheres, table), " << worst_curved
                                                << " m/rad (with a cylinder)");
  // Boxes and spheres: exact witness points, the finite differences' own error dominates.
  CHECK(worst_flat < 1e-7);
  // GJK's witness points on a cylinder's rim are good to about 1e-5 (measured 1.04e-5); the
  // distance itself to 1e-11 m, so this is the error of the normal, not of the formula.
  CHECK(worst_curved < 3e-5);
}

TEST_CASE("link Jacobians from link poses alone match the analytic ones", "[collision]") {
  const SelfCollisionModel<ToyHand> a_model(toy_options());
  const SelfCollisionModel<ToyHandPosesOnly> b_model(toy_options());
  SelfCollisionData<ToyHand> a(a_model);
  SelfCollisionData<ToyHandPosesOnly> b(b_model);
  for (const Q& q : separated_configurations(a_model, 20, 1e-3, 8)) {
    compute_link_jacobians(a_model, a, q);
    compute_link_jacobians(b_model, b, q);
    for (int k = 0; k < ToyHand::num_links; ++k)
      CHECK((a.link_jacobians[static_cast<std::size_t>(k)] - b.link_jacobians[static_cast<std::size_t>(k)])
                .cwiseAbs()
                .maxCoeff() < 1e-8);
  }
}

TEST_CASE("the Jacobian of a point fixed on a link matches finite differences of its position", "[collision]") {
  const SelfCollisionModel<ToyHand> model(toy_options());
  SelfCollisionData<ToyHand> data(model);
  std::array<ToyHand::Pose, ToyHand::num_links> plus, minus;
  const Eigen::Vector3d local(0.01, -0.02, 0.03);  // in the link frame
  constexpr double h = 1e-6;
  for (const Q& q : separated_configurations(model, 10, 1e-3, 10)) {
    compute_link_jacobians(model, data, q);
    for (int k = 0; k < ToyHand::num_links; ++k) {
      Eigen::Matrix<double, 3, ToyHand::dof> jac;
      point_jacobian(data, k, data.link_poses[static_cast<std::size_t>(k)] * local, jac);
      for (int j = 0; j < ToyHand::dof; ++j) {
        Q qp = q, qm = q;
        qp(j) += h;
        qm(j) -= h;
        ToyHand::link_poses(qp, plus);
        ToyHand::link_poses(qm, minus);
        const Eigen::Vector3d fd =
            (plus[static_cast<std::size_t>(k)] * local - minus[static_cast<std::size_t>(k)] * local) / (2 * h);
        CHECK((fd - jac.col(j)).norm() < 1e-8);
      }
    }
  }
}

TEST_CASE("beyond the cutoff a pair reports a lower bound, within it the exact distance", "[collision]") {
  SelfCollisionOptions exact_options = toy_options();
  SelfCollisionOptions cut_options = toy_options();
  cut_options.distance_cutoff_m = 0.03;
  const SelfCollisionModel<ToyHand> exact_model(exact_options), cut_model(cut_options);
  SelfCollisionData<ToyHand> exact(exact_model), cut(cut_model);
  for (const Q& q : separated_configurations(exact_model, 20, 1e-3, 9)) {
    compute_distances(exact_model, exact, q);
    compute_distances(cut_model, cut, q);
    for (std::size_t i = 0; i < exact.distances.size(); ++i) {
      if (cut.distances[i].exact) {
        CHECK(cut.distances[i].distance_m == exact.distances[i].distance_m);
      } else {
        CHECK(cut.distances[i].distance_m > 0.03);
        CHECK(cut.distances[i].distance_m <= exact.distances[i].distance_m + 1e-12);
      }
    }
    CHECK(cut.min_distance() == exact.min_distance());
  }
}

TEST_CASE("the penalty gradient matches finite differences of the penalty", "[collision]") {
  const SelfCollisionModel<ToyHand> model(toy_options());
  SelfCollisionData<ToyHand> data(model);
  constexpr double margin = 0.03, h = 1e-6;
  Q q = Q::Zero();
  q << 0.1, -0.2, -0.3, 0.2, 0.01, 0.3;
  Q gradient, ignored;
  const double penalty = collision_penalty(model, data, q, margin, gradient);
  REQUIRE(penalty > 0);
  for (int j = 0; j < ToyHand::dof; ++j) {
    Q qp = q, qm = q;
    qp(j) += h;
    qm(j) -= h;
    const double fd =
        (collision_penalty(model, data, qp, margin, ignored) - collision_penalty(model, data, qm, margin, ignored)) /
        (2 * h);
    CHECK(gradient(j) == Approx(fd).epsilon(1e-4).margin(1e-10));
  }
}

TEST_CASE("the IK constraint rows hold the closest pairs below the margin, closest first", "[collision]") {
  const SelfCollisionModel<ToyHand> model(toy_options());
  const CollisionConstraintRows<ToyHand, 3> rows(model, 0.03);
  Eigen::Matrix<double, 3, 1> r;
  Eigen::Matrix<double, 3, ToyHand::dof> jac;
  const double closest = rows.rows(Q::Zero(), r, jac);
  // The expected rows: the three smallest distances below the margin, in increasing order.
  const auto& data = rows.data();
  std::vector<double> below;
  for (const PairResult& d : data.distances)
    if (d.distance_m < 0.03) below.push_back(d.distance_m);
  std::sort(below.begin(), below.end());
  REQUIRE(below.size() > 3);
  CHECK(closest == below[0]);
  for (int k = 0; k < 3; ++k) CHECK(r(k) == Approx(0.03 - below[static_cast<std::size_t>(k)]).margin(1e-15));
  // Each row is the gradient of its pair (checked against finite differences above).
  SelfCollisionData<ToyHand> reference(model);
  compute_distance_jacobians(model, reference, Q::Zero());
  for (int k = 0; k < 3; ++k) {
    bool found = false;
    for (std::size_t i = 0; i < reference.distances.size(); ++i)
      if (std::abs(0.03 - reference.distances[i].distance_m - r(k)) < 1e-15 &&
          (reference.distance_jacobians.row(static_cast<Eigen::Index>(i)) - jac.row(k)).norm() < 1e-12)
        found = true;
    CHECK(found);
  }
  // Far from everything no row is active.
  const CollisionConstraintRows<ToyHand, 3> loose(model, 0.001);
  loose.rows(Q::Zero(), r, jac);
  CHECK(r.isZero());
  CHECK(jac.isZero());
  // A copy has its own workspace and gives the same rows.
  const CollisionConstraintRows<ToyHand, 3> copy = rows;
  Eigen::Matrix<double, 3, 1> r1, r2;
  Eigen::Matrix<double, 3, ToyHand::dof> jac1, jac2;
  rows.rows(Q::Zero(), r1, jac1);
  copy.rows(Q::Zero(), r2, jac2);
  CHECK(r2 == r1);
  CHECK(&copy.data() != &rows.data());
}

TEST_CASE("unknown link names in the options are rejected with the name", "[collision]") {
  SelfCollisionOptions palm = SelfCollisionOptions::without_hand();
  palm.palm_link = "no_such_palm";
  CHECK_THROWS_WITH(SelfCollisionModel<ToyHand>(palm), Catch::Contains("'no_such_palm'"));
  SelfCollisionOptions pair = toy_options();
  pair.excluded_link_pairs = {{"tip_a", "tip_z"}};
  CHECK_THROWS_WITH(SelfCollisionModel<ToyHand>(pair), Catch::Contains("'tip_z'"));
  pair.excluded_link_pairs = {{"tip_a", "tip_b"}};
  const SelfCollisionModel<ToyHand> excluded(pair);
  CHECK(checked_link_pairs(excluded).count({"tip_a", "tip_b"}) == 0);
}
