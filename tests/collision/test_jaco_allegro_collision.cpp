// hudor::collision on the generated JACO + Allegro model (include/hudor/robots/jaco_allegro.hpp,
// from robots/jaco_allegro.urdf): the pairs it checks, contact-free and colliding poses, and
// gradients against finite differences and the generated Jacobians.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <set>
#include <tuple>
#include <string>

#include "hudor/collision/self_collision.hpp"
#include "hudor/robots/jaco_allegro.hpp"
#include "hudor/robots/hand_traits.hpp"

namespace {

using namespace hudor::collision;
using Robot = hudor::robots::JacoAllegro;
using Q = Eigen::Matrix<double, Robot::dof, 1>;

int link(std::string_view name) {
  const int k = SelfCollisionModel<Robot>::link_index(name);
  REQUIRE(k >= 0);
  return k;
}

// The candle pose (joints 2 and 3 at 180 deg, the others 0) with the hand at mid-range.
Q candle_mid_hand() {
  Q q = Q::Zero();
  for (int j = 0; j < Robot::dof; ++j)
    if (std::isfinite(Robot::lower_limits[static_cast<std::size_t>(j)]))
      q(j) = 0.5 * (Robot::lower_limits[static_cast<std::size_t>(j)] + Robot::upper_limits[static_cast<std::size_t>(j)]);
  return q;
}

const CollisionPair* find_pair(const SelfCollisionModel<Robot>& model, std::string_view a, std::string_view b) {
  const int la = link(a), lb = link(b);
  for (const CollisionPair& p : model.pairs())
    if ((p.link_a == la && p.link_b == lb) || (p.link_a == lb && p.link_b == la)) return &p;
  return nullptr;
}

std::string pair_name(const CollisionPair& p) {
  return std::string(Robot::link_names[static_cast<std::size_t>(p.link_a)]) + " - " +
         (p.link_b < 0 ? std::string("table") : std::string(Robot::link_names[static_cast<std::size_t>(p.link_b)]));
}

Q random_configuration(std::mt19937_64& rng) {
  Q q;
  for (int j = 0; j < Robot::dof; ++j) {
    double lo = Robot::lower_limits[static_cast<std::size_t>(j)], hi = Robot::upper_limits[static_cast<std::size_t>(j)];
    if (!std::isfinite(lo)) {
      lo = -std::numbers::pi;
      hi = std::numbers::pi;
    }
    q(j) = std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  return q;
}

}  // namespace

TEST_CASE("JACO+Allegro: four fingers, and no pair within a rigid body or across one joint", "[collision]") {
  const SelfCollisionModel<Robot> model;
  CHECK(model.num_fingers() == 4);
  // Rigid: link_6, mount, palm; distal links and their tips.
  CHECK(model.body_of_link(link("allegro_palm")) == model.body_of_link(link("j2n6s300_link_6")));
  CHECK(model.body_of_link(link("index_tip")) == model.body_of_link(link("allegro_link_3")));
  for (const auto& [a, b] : std::vector<std::pair<std::string_view, std::string_view>>{
           {"j2n6s300_link_6", "allegro_palm"}, {"j2n6s300_link_5", "allegro_palm"}, {"allegro_palm", "allegro_link_0"},
           {"allegro_palm", "allegro_link_12"}, {"allegro_link_2", "index_tip"}, {"allegro_link_3", "index_tip"},
           {"j2n6s300_link_4", "j2n6s300_link_5"}, {"allegro_palm", "allegro_link_13"}})
    CHECK(find_pair(model, a, b) == nullptr);
  const std::vector<std::tuple<std::string_view, std::string_view, PairKind>> kept{
      {"allegro_link_1", "allegro_palm", PairKind::finger_palm},  {"thumb_tip", "allegro_palm", PairKind::finger_palm},
      {"index_tip", "thumb_tip", PairKind::finger_finger},         {"allegro_link_1", "allegro_link_3", PairKind::finger_finger},
      {"j2n6s300_link_4", "allegro_palm", PairKind::hand_arm},     {"j2n6s300_link_2", "middle_tip", PairKind::hand_arm},
      {"j2n6s300_link_6", "allegro_link_1", PairKind::hand_arm},   {"j2n6s300_link_4", "j2n6s300_link_6", PairKind::arm_arm}};
  for (const auto& [a, b, kind] : kept) {
    INFO(a << " - " << b);
    const CollisionPair* p = find_pair(model, a, b);
    REQUIRE(p != nullptr);
    CHECK(p->kind == kind);
  }
}

TEST_CASE("JACO+Allegro in the candle pose with the hand at mid-range is free of contact", "[collision]") {
  const SelfCollisionModel<Robot> model;
  SelfCollisionData<Robot> data(model);
  compute_distances(model, data, candle_mid_hand());
  INFO("closest: " << pair_name(model.pairs()[static_cast<std::size_t>(data.closest_pair)]) << " at "
                   << data.min_distance() << " m");
  CHECK(data.min_distance() > 0.005);  // measured 6.2 mm, palm - thumb proximal
}

TEST_CASE("JACO+Allegro index and middle abducted towards each other are in contact", "[collision]") {
  const SelfCollisionModel<Robot> model;
  SelfCollisionData<Robot> data(model);
  Q q = candle_mid_hand();
  q(6) = -0.47;  // index abduction, to its lower limit
  q(10) = 0.47;  // middle abduction, to its upper limit
  compute_distances(model, data, q);
  REQUIRE(data.in_collision());
  const CollisionPair& worst = model.pairs()[static_cast<std::size_t>(data.closest_pair)];
  INFO(pair_name(worst) << " at " << data.min_distance() << " m");
  CHECK(worst.kind == PairKind::finger_finger);
  CHECK(model.finger_of_link(worst.link_a) != model.finger_of_link(worst.link_b));
  CHECK(std::set<int>{model.finger_of_link(worst.link_a), model.finger_of_link(worst.link_b)} ==
        std::set<int>{model.finger_of_link(link("index_tip")), model.finger_of_link(link("middle_tip"))});
}

TEST_CASE("JACO+Allegro hand lowered into a table is in contact with it", "[collision]") {
  SelfCollisionOptions o = SelfCollisionOptions::for_robot<Robot>();
  const Q q = candle_mid_hand();
  const double lowest_tip_z = Robot::tip_positions(q).row(2).minCoeff();
  o.table = Table::halfspace({0, 0, 1}, lowest_tip_z);  // table top through the lowest tip centre
  const SelfCollisionModel<Robot> model(o);
  SelfCollisionData<Robot> data(model);
  compute_distances(model, data, q);
  const CollisionPair& worst = model.pairs()[static_cast<std::size_t>(data.closest_pair)];
  CHECK(worst.kind == PairKind::hand_table);
  CHECK(data.min_distance() <= -0.012 + 1e-12);  // at least the tip sphere radius below the top
}

TEST_CASE("JACO+Allegro link Jacobians equal the generated tip frame Jacobians", "[collision]") {
  const SelfCollisionModel<Robot> model;
  SelfCollisionData<Robot> data(model);
  std::mt19937_64 rng(11);
  for (int n = 0; n < 50; ++n) {
    const Q q = random_configuration(rng);
    compute_link_jacobians(model, data, q);
    for (int t = 0; t < Robot::num_tips; ++t) {
      const auto expected = Robot::tip_frame_jacobian(q, t);
      const auto& ours = data.link_jacobians[static_cast<std::size_t>(Robot::tip_links[static_cast<std::size_t>(t)])];
      CHECK((ours - expected).cwiseAbs().maxCoeff() < 1e-12);
    }
  }
}

TEST_CASE("JACO+Allegro distance gradients match central finite differences", "[collision]") {
  SelfCollisionOptions o = SelfCollisionOptions::for_robot<Robot>();
  o.table = Table::halfspace({0, 0, 1}, 0.0);
  const SelfCollisionModel<Robot> model(o);
  SelfCollisionData<Robot> data(model), probe(model);
  std::mt19937_64 rng(12);
  constexpr double h = 1e-6;
  double worst = 0;
  std::string worst_pair;
  int tested = 0;
  while (tested < 8) {
    const Q q = random_configuration(rng);
    compute_distances(model, data, q);
    if (data.min_distance() < 2e-3) continue;  // witness points of touching shapes are not unique
    ++tested;
    compute_distance_jacobians(model, data, q);
    for (int j = 0; j < Robot::dof; ++j) {
      Q qp = q, qm = q;
      qp(j) += h;
      qm(j) -= h;
      compute_distances(model, probe, qp);
      const auto plus = probe.distances;
      compute_distances(model, probe, qm);
      for (std::size_t i = 0; i < model.pairs().size(); ++i) {
        const double fd = (plus[i].distance_m - probe.distances[i].distance_m) / (2 * h);
        const double error = std::abs(fd - data.distance_jacobians(static_cast<Eigen::Index>(i), j));
        if (error > worst) {
          worst = error;
          worst_pair = pair_name(model.pairs()[i]) + " joint " + std::to_string(j);
        }
      }
    }
  }
  INFO("worst |analytic - finite difference| " << worst << " m/rad at " << worst_pair);
  CHECK(worst < 3e-5);
}
