// DrQ-v2 at HuDOR's sizes (observation 17, action 12): one full update (critic, actor, targets)
// and act() latency. Names pair with bench/policy/drqv2_torch.py's JSON.
// The allocs counter is calls of the global operator new per iteration; Eigen's own heap use
// (std::malloc) is checked by tests/policy/test_no_allocation.cpp with EIGEN_RUNTIME_NO_MALLOC.

#include <benchmark/benchmark.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "hudor/policy/drqv2.hpp"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

// GCC cannot see that these replace the global pair together.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace {

using hudor::policy::DrqV2;
using hudor::policy::DrqV2Config;
using hudor::policy::Rng;

DrqV2Config bench_config(long hidden, long batch) {
  DrqV2Config c;
  c.obs_dim = 17;
  c.action_dim = 12;
  c.hidden = {hidden, hidden};
  c.batch_size = batch;
  c.replay_capacity = 4096;
  c.num_expl_steps = 0;
  c.num_seed_steps = 1'000'000'000;  // observe() only stores; the loop calls update() itself
  return c;
}

// A learner with 4096 random transitions in episodes of 120 steps.
DrqV2<float> filled_learner(long hidden, long batch) {
  DrqV2<float> learner(bench_config(hidden, batch));
  Rng rng(3);
  Eigen::VectorXf obs(17), next(17), action(12);
  for (int t = 0; t < 4096; ++t) {
    for (int i = 0; i < 17; ++i) obs[i] = static_cast<float>(rng.normal());
    for (int i = 0; i < 17; ++i) next[i] = static_cast<float>(rng.normal());
    for (int i = 0; i < 12; ++i) action[i] = static_cast<float>(rng.uniform(-1, 1));
    learner.observe(obs, action, rng.normal(), next, false, t % 120 == 119);
  }
  return learner;
}

void BM_DrqV2Update(benchmark::State& state) {
  DrqV2<float> learner = filled_learner(state.range(0), state.range(1));
  learner.update();
  const long before = g_allocations.load();
  for (auto _ : state) {
    learner.update();
    benchmark::DoNotOptimize(learner.actor().params().data());
  }
  state.counters["allocs"] = benchmark::Counter(static_cast<double>(g_allocations.load() - before),
                                                benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_DrqV2Update)->ArgNames({"hidden", "batch"})->Args({64, 64})->Args({256, 256})->Args({1024, 256})
    ->Unit(benchmark::kMicrosecond);

// act() in training mode (actor forward on one observation, normalisation, Gaussian noise).
void BM_DrqV2Act(benchmark::State& state) {
  DrqV2<float> learner = filled_learner(state.range(0), 64);
  Eigen::VectorXf obs = Eigen::VectorXf::Constant(17, 0.3f);
  const long before = g_allocations.load();
  for (auto _ : state) {
    const auto& a = learner.act(obs, false);
    benchmark::DoNotOptimize(a.data());
    obs[0] += 1e-7f;
  }
  state.counters["allocs"] = benchmark::Counter(static_cast<double>(g_allocations.load() - before),
                                                benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_DrqV2Act)->ArgNames({"hidden", "batch"})->Args({64, 1})->Args({256, 1})->Args({1024, 1});

}  // namespace

BENCHMARK_MAIN();
