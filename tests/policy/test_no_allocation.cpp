// The hot paths allocate nothing after construction: Mlp forward / backward, DrqV2::act(),
// DrqV2::observe() with its updates, DrqV2::update() and ResidualPolicy::act().
// Two independent detectors (tests/support/allocation_detectors.hpp): a replaced global operator
// new that counts calls (not under AddressSanitizer) and Eigen's EIGEN_RUNTIME_NO_MALLOC check.

#include "allocation_detectors.hpp"  // first: before any Eigen header

#include <catch2/catch.hpp>

#include "hudor/policy/policy.hpp"
#include "reference_tasks.hpp"

using namespace hudor::policy;
using hudor::test::allocations_during;

namespace {
int* volatile g_escape = nullptr;

DrqV2Config config(Eigen::Index hidden, Eigen::Index batch) {
  DrqV2Config c;
  c.hidden = {hidden, hidden};
  c.batch_size = batch;
  c.replay_capacity = 2000;
  c.num_expl_steps = 100;
  c.num_seed_steps = 100;
  c.obs_stats_steps = 100;
  return c;
}

}  // namespace

TEST_CASE("the detectors see an allocation", "[policy][allocation]") {
  const auto [news, eigen] = allocations_during([] {
    Eigen::VectorXf v(1000);
    v.setZero();
    g_escape = new int(3);  // through a volatile, so the pair cannot be elided
    delete g_escape;
  });
#ifdef HUDOR_COUNT_ALLOCATIONS
  CHECK(news == 1);
#endif
  CHECK(eigen >= 1);
}

TEST_CASE("Mlp forward and backward allocate nothing", "[policy][allocation]") {
  for (const bool layer_norm : {false, true}) {
    Rng rng(1);
    nn::Mlp<float> net({29, 12, {64, 64}, layer_norm, true}, 64, rng);
    const nn::Matrix<float> x = nn::Matrix<float>::Random(29, 64);
    const nn::Matrix<float> dy = nn::Matrix<float>::Random(12, 64);
    const auto [news, eigen] = allocations_during([&] {
      net.forward(x);
      net.backward(dy, true, true);
      net.forward(x.leftCols(1));
    });
    CHECK(news == 0);
    CHECK(eigen == 0);
  }
}

// Beyond HuDOR's sizes Eigen's GEMM packs panels larger than EIGEN_STACK_ALLOCATION_LIMIT
// (128 KiB) and mallocs them per product (measured: hidden 256 / batch 256); see docs/perf/policy.md.
TEST_CASE("DrqV2 act, observe and update allocate nothing at HuDOR's sizes", "[policy][allocation]") {
  DrqV2<float> learner(config(64, 64));
  Rng rng(2);
  Eigen::Matrix<float, 17, 1> obs;
  Eigen::Matrix<float, 17, 1> next;
  Eigen::Matrix<float, 12, 1> action;
  const auto one_step = [&](int t) {
    for (int i = 0; i < 17; ++i) obs[i] = static_cast<float>(rng.normal());
    for (int i = 0; i < 17; ++i) next[i] = static_cast<float>(rng.normal());
    action = learner.act(obs, false);
    learner.observe(obs, action, -1.0, next, false, t % 50 == 49);
  };
  for (int t = 0; t < 120; ++t) one_step(t);  // past the seed steps: updates run
  REQUIRE(learner.critic_updates() > 0);
  const auto [news, eigen] = allocations_during([&] {
    for (int t = 120; t < 140; ++t) one_step(t);
    learner.update();
    learner.act(obs, true);
  });
  CHECK(news == 0);
  CHECK(eigen == 0);
}

TEST_CASE("DrqV2 act allocates nothing at hidden 1024", "[policy][allocation]") {
  DrqV2<float> learner(config(1024, 8));
  const Eigen::Matrix<float, 17, 1> obs = Eigen::Matrix<float, 17, 1>::Constant(0.2f);
  const auto [news, eigen] = allocations_during([&] {
    learner.act(obs, false);
    learner.act(obs, true);
  });
  CHECK(news == 0);
  CHECK(eigen == 0);
}

TEST_CASE("ResidualPolicy act allocates nothing", "[policy][allocation]") {
  ResidualPolicyConfig<4> c = hudor::test::config_for(hudor::test::k_music_box);
  c.learner.replay_capacity = 1000;
  ResidualPolicy<float, 4> policy(c);
  ResidualObservation<float, 4> o;
  policy.begin_episode();
  const auto [news, eigen] = allocations_during([&] {
    for (int s = 0; s < 50; ++s) {
      o.targets.setConstant(0.01f * static_cast<float>(s));
      policy.act(o);
      policy.act(o, true);
    }
  });
  CHECK(news == 0);
  CHECK(eigen == 0);
}
