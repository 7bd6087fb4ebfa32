// The per-query path allocates nothing of its own. Counted with a replaced global operator new
// on a robot whose shapes are spheres and whose table is a half-space, the cases where FCL itself
// allocates nothing either (its GJK allocates small support objects for boxes and cylinders).

#include <catch2/catch.hpp>

#include <array>

#include "hudor/collision/self_collision.hpp"
#include "allocation_counter.hpp"
#include "hudor_test_support.hpp"
#include "toy_hand.hpp"

namespace {

using namespace hudor::collision;

// The toy hand with every shape replaced by a sphere of similar size at the same place.
struct ToySpheres : hudor::test::ToyHand {
  static constexpr std::array<hudor::CollisionShape, 9> collision_shapes = [] {
    auto shapes = hudor::test::ToyHand::collision_shapes;
    for (auto& s : shapes) {
      s.type = hudor::ShapeType::sphere;
      s.size = {0.01, 0, 0};
    }
    return shapes;
  }();
};

}  // namespace

TEST_CASE("distances, gradients and IK rows allocate nothing per query", "[collision]") {
#ifndef HUDOR_COUNT_ALLOCATIONS
  HUDOR_SKIP("allocations are not counted under AddressSanitizer");
#else
  SelfCollisionOptions o = SelfCollisionOptions::without_hand();
  o.palm_link = "palm";
  o.table = Table::halfspace({0, 0, 1}, 0.3);
  const SelfCollisionModel<ToySpheres> model(o);
  SelfCollisionData<ToySpheres> data(model);
  const CollisionConstraintRows<ToySpheres, 4> rows(model, 0.05);
  Eigen::Matrix<double, 6, 1> q, gradient;
  q << 0.1, -0.2, 0.3, -0.4, 0.01, 0.5;
  Eigen::Matrix<double, 4, 1> r;
  Eigen::Matrix<double, 4, 6> jac;
  // Warm up: FCL builds its static dispatch table on the first call.
  compute_distance_jacobians(model, data, q);
  rows.rows(q, r, jac);

  namespace allocations = hudor::test::allocations;
  CHECK(allocations::during([&] {
          for (int i = 0; i < 10; ++i) {
            q(0) += 0.01;
            compute_distances(model, data, q);
            compute_distance_jacobians(model, data, q);
            collision_penalty(model, data, q, 0.05, gradient);
            rows.rows(q, r, jac);
          }
        }) == 0);
  // The counter does see allocations.
  std::array<double, 4>* volatile probe = nullptr;  // volatile: not elided
  CHECK(allocations::during([&] { probe = new std::array<double, 4>{}; }) == 1);
  delete probe;
  CHECK(model.pairs().size() > 20);  // the loop did run real queries
  CHECK(r(0) > 0);
#endif
}
