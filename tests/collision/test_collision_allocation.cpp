// The per-query path allocates nothing of its own. Counted with a replaced global operator new
// on a robot whose shapes are spheres and whose table is a half-space, the cases where FCL itself
// allocates nothing either (its GJK allocates small support objects for boxes and cylinders).

#include <catch2/catch.hpp>

#include <atomic>
#include <cstdlib>
#include <new>

#include "hudor/collision/self_collision.hpp"
#include "hudor_test_support.hpp"
#include "toy_hand.hpp"

// AddressSanitizer replaces operator new itself; a second replacement mixes the allocators.
#if !defined(__SANITIZE_ADDRESS__)
#define HUDOR_COUNT_ALLOCATIONS 1
#endif

#ifdef HUDOR_COUNT_ALLOCATIONS
namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace

// The replacements pair operator new with malloc and delete with free, as required; GCC's
// inliner misreads them as mismatched under the sanitizer build.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t size) {
  if (g_counting) ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop
#endif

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

  g_allocations = 0;
  g_counting = true;
  for (int i = 0; i < 10; ++i) {
    q(0) += 0.01;
    compute_distances(model, data, q);
    compute_distance_jacobians(model, data, q);
    collision_penalty(model, data, q, 0.05, gradient);
    rows.rows(q, r, jac);
  }
  g_counting = false;
  CHECK(g_allocations == 0);
  // The counter does see allocations.
  g_counting = true;
  std::array<double, 4>* volatile probe = new std::array<double, 4>{};  // volatile: not elided
  g_counting = false;
  delete probe;
  CHECK(g_allocations == 1);
  CHECK(model.pairs().size() > 20);  // the loop did run real queries
  CHECK(r(0) > 0);
#endif
}
