// hudor-bench-ik: the fingertip IK of the JACO + Allegro (22 DOF, four fingertips).
//  - *ControlStep: one warm-started solve per frame along a smooth joint trajectory whose
//    fingertips are the targets (each joint a sinusoid within its limits peaking at 0.1 rad/s on
//    the arm and 1 rad/s on the hand: a demonstration's pace), frame period as the argument (ms):
//    the solve a retargeting (5 Hz) or control (30, 100 Hz) loop runs.
//  - *ColdSolve: random reachable targets (FK of uniform configurations), seed at mid-limits;
//    DlsColdSolveRestarts adds up to 20 random restarts (reproducible, no time budget).
//  - DlsIteration: one LM iteration (max_iterations = 1) from a nearby seed.

#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "hudor/retarget/damped_least_squares_ik.hpp"
#include "hudor/retarget/gradient_descent_ik.hpp"
#include "hudor/robots/jaco_allegro.hpp"
#include "hudor/robots/hand_traits.hpp"

namespace {

using Robot = hudor::robots::JacoAllegro;
using Config = hudor::Configuration<Robot>;
using Tips = hudor::TipPositions<Robot>;
namespace rt = hudor::retarget;

// A smooth reachable trajectory: q_j(t) = centre_j + amplitude_j sin(omega_j t + phase_j), with
// peak speed amplitude_j omega_j of 0.1 rad/s (arm) or 1 rad/s (hand).
std::vector<Config> smooth_trajectory(double period_s, int frames) {
  const rt::JointBounds<Robot> b = rt::JointBounds<Robot>::from_model();
  const Config mid = hudor::mid_limits<Robot>();
  const auto hand = rt::hand_joint_mask<Robot>();
  std::vector<Config> out(frames);
  for (int k = 0; k < frames; ++k) {
    for (int j = 0; j < Robot::dof; ++j) {
      const double half_range = std::isfinite(b.upper[j]) ? 0.3 * (b.upper[j] - b.lower[j]) : 1.0;
      const double amplitude = std::min(half_range, 0.5);
      const double omega = (hand[j] ? 1.0 : 0.1) / amplitude;
      out[k][j] = mid[j] + amplitude * std::sin(omega * k * period_s + 0.7 * j);
    }
  }
  return out;
}

template <class Solver>
void control_step(benchmark::State& state, const Solver& ik) {
  const double period_s = 1e-3 * static_cast<double>(state.range(0));
  const std::vector<Config> qs = smooth_trajectory(period_s, 2000);
  std::vector<Tips> targets(qs.size());
  for (std::size_t k = 0; k < qs.size(); ++k) targets[k] = Robot::tip_positions(qs[k]);
  Config q = qs[0];
  std::size_t k = 1;
  long iterations = 0, converged = 0, solves = 0;
  for (auto _ : state) {
    const auto r = ik.solve(targets[k], q);
    q = r.q;
    iterations += r.iterations;
    converged += r.status == rt::IkStatus::converged;
    ++solves;
    benchmark::DoNotOptimize(q.data());
    if (++k == qs.size()) {
      k = 1;
      q = qs[0];
    }
  }
  state.counters["iterations"] = benchmark::Counter(static_cast<double>(iterations) / solves);
  state.counters["converged"] = benchmark::Counter(static_cast<double>(converged) / solves);
}

template <class Solver>
void cold_solve(benchmark::State& state, const Solver& ik) {
  hudor::SplitMix64 rng(5);
  std::vector<Tips> targets(1000);
  for (auto& t : targets) t = Robot::tip_positions(hudor::random_configuration<Robot>(rng));
  const Config seed = hudor::mid_limits<Robot>();
  std::size_t k = 0;
  long converged = 0, solves = 0, iterations = 0;
  double residual = 0;
  for (auto _ : state) {
    const auto r = ik.solve(targets[k], seed);
    benchmark::DoNotOptimize(r.q.data());
    converged += r.status == rt::IkStatus::converged;
    iterations += r.iterations;
    residual += r.residual_m;
    ++solves;
    k = (k + 1) % targets.size();
  }
  state.counters["converged"] = benchmark::Counter(static_cast<double>(converged) / solves);
  state.counters["iterations"] = benchmark::Counter(static_cast<double>(iterations) / solves);
  state.counters["mean_residual_mm"] = benchmark::Counter(1e3 * residual / solves);
}

void DlsControlStep(benchmark::State& state) { control_step(state, rt::DampedLeastSquaresIk<Robot>()); }
void GdControlStep(benchmark::State& state) { control_step(state, rt::GradientDescentIk<Robot>()); }
void DlsColdSolve(benchmark::State& state) { cold_solve(state, rt::DampedLeastSquaresIk<Robot>()); }
void GdColdSolve(benchmark::State& state) { cold_solve(state, rt::GradientDescentIk<Robot>()); }
void DlsColdSolveRestarts(benchmark::State& state) {
  rt::DampedLeastSquaresOptions<Robot> o;
  o.restarts.max_restarts = 20;
  cold_solve(state, rt::DampedLeastSquaresIk<Robot>(o));
}

void DlsIteration(benchmark::State& state) {
  rt::DampedLeastSquaresOptions<Robot> o;
  o.max_iterations = 1;
  const rt::DampedLeastSquaresIk<Robot> ik(o);
  hudor::SplitMix64 rng(9);
  const Config q = hudor::random_configuration<Robot>(ik.bounds().lower, ik.bounds().upper, rng);
  Config seed = q;
  for (int j = 0; j < Robot::dof; ++j) seed[j] += rng.uniform(-0.05, 0.05);
  seed = ik.bounds().clamp(seed);
  const Tips targets = Robot::tip_positions(q);
  for (auto _ : state) {
    const auto r = ik.solve(targets, seed);
    benchmark::DoNotOptimize(r.q.data());
  }
}

void FkJacobian(benchmark::State& state) {
  Config q = hudor::mid_limits<Robot>();
  Tips p;
  hudor::TipJacobian<Robot> jac;
  for (auto _ : state) {
    Robot::tip_positions_and_jacobian(q, p, jac);
    benchmark::DoNotOptimize(jac.data());
    q[0] += 1e-9;
  }
}

}  // namespace

BENCHMARK(DlsControlStep)->Arg(10)->Arg(33)->Arg(200)->Unit(benchmark::kMicrosecond);
BENCHMARK(GdControlStep)->Arg(10)->Arg(33)->Arg(200)->Unit(benchmark::kMicrosecond);
BENCHMARK(DlsColdSolve)->Unit(benchmark::kMicrosecond);
BENCHMARK(DlsColdSolveRestarts)->Unit(benchmark::kMicrosecond);
BENCHMARK(GdColdSolve)->Unit(benchmark::kMicrosecond);
BENCHMARK(DlsIteration)->Unit(benchmark::kMicrosecond);
BENCHMARK(FkJacobian)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
