// hudor::collision on the generated JACO + Allegro (341 self pairs + 21 hand-table pairs):
// every pair exact, with a 2 cm cutoff (capsule bounds beyond it), gradients of all pairs, and
// the 8-row IK constraint term at a 1 cm margin, and one trajectory step of the fingertip IK with
// and without the table rows (TableClearanceIk against DampedLeastSquaresIk, the same problems:
// the tips of a configuration moved by up to 0.02 rad per joint, seeded from the unmoved one).
// Configurations are random within the limits and contact-free, pre-generated and rotated through.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "hudor/collision/self_collision.hpp"
#include "hudor/retarget/table_clearance_ik.hpp"
#include "hudor/robots/jaco_allegro.hpp"
#include "hudor/robots/hand_traits.hpp"

namespace {

using namespace hudor::collision;
using Robot = hudor::robots::JacoAllegro;
using Q = Eigen::Matrix<double, Robot::dof, 1>;

SelfCollisionOptions options(double cutoff_m) {
  SelfCollisionOptions o = SelfCollisionOptions::for_robot<Robot>();
  o.table = Table::halfspace({0, 0, 1}, 0.0);
  o.distance_cutoff_m = cutoff_m;
  return o;
}

const std::vector<Q>& configurations() {
  static const std::vector<Q> out = [] {
    const SelfCollisionModel<Robot> model(options(std::numeric_limits<double>::infinity()));
    SelfCollisionData<Robot> data(model);
    std::mt19937_64 rng(5);
    std::vector<Q> qs;
    while (qs.size() < 64) {
      Q q;
      for (int j = 0; j < Robot::dof; ++j) {
        double lo = Robot::lower_limits[static_cast<std::size_t>(j)], hi = Robot::upper_limits[static_cast<std::size_t>(j)];
        if (!std::isfinite(lo)) {
          lo = -std::numbers::pi;
          hi = std::numbers::pi;
        }
        q(j) = std::uniform_real_distribution<double>(lo, hi)(rng);
      }
      compute_distances(model, data, q);
      if (data.min_distance() > 0) qs.push_back(q);
    }
    return qs;
  }();
  return out;
}

void run_distances(benchmark::State& state, double cutoff_m) {
  const SelfCollisionModel<Robot> model(options(cutoff_m));
  SelfCollisionData<Robot> data(model);
  const auto& qs = configurations();
  std::size_t i = 0;
  for (auto _ : state) {
    compute_distances(model, data, qs[i++ % qs.size()]);
    benchmark::DoNotOptimize(data.closest_pair);
  }
  state.counters["pairs"] = static_cast<double>(model.pairs().size());
}

void BM_distances_exact(benchmark::State& state) { run_distances(state, std::numeric_limits<double>::infinity()); }
void BM_distances_cutoff_2cm(benchmark::State& state) { run_distances(state, 0.02); }

void BM_distance_jacobians_cutoff_2cm(benchmark::State& state) {
  const SelfCollisionModel<Robot> model(options(0.02));
  SelfCollisionData<Robot> data(model);
  const auto& qs = configurations();
  std::size_t i = 0;
  for (auto _ : state) {
    compute_distance_jacobians(model, data, qs[i++ % qs.size()], 0.02);
    benchmark::DoNotOptimize(data.distance_jacobians.data());
  }
}

void BM_constraint_rows_8_margin_1cm(benchmark::State& state) {
  const SelfCollisionModel<Robot> model(options(std::numeric_limits<double>::infinity()));
  const CollisionConstraintRows<Robot, 8> rows(model, 0.01);
  Eigen::Matrix<double, 8, 1> r;
  Eigen::Matrix<double, 8, Robot::dof> jac;
  const auto& qs = configurations();
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(rows.rows(qs[i++ % qs.size()], r, jac));
}

// A control step: the seed, and tip targets of the seed moved by up to 0.02 rad per joint.
struct Step {
  Q seed;
  hudor::TipPositions<Robot> targets;
};

const std::vector<Step>& steps() {
  static const std::vector<Step> out = [] {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> d(-0.02, 0.02);
    const hudor::retarget::JointBounds<Robot> bounds = hudor::retarget::JointBounds<Robot>::from_model();
    std::vector<Step> s;
    for (const Q& q : configurations()) {
      Q moved = q;
      for (int j = 0; j < Robot::dof; ++j) moved(j) += d(rng);
      s.push_back({q, Robot::tip_positions(bounds.clamp(moved))});
    }
    return s;
  }();
  return out;
}

template <class Solver>
void run_ik_step(benchmark::State& state, const Solver& solver) {
  const auto& problems = steps();
  std::size_t i = 0;
  double residual = 0;
  for (auto _ : state) {
    const Step& p = problems[i++ % problems.size()];
    const auto result = solver.solve(p.targets, p.seed);
    residual = std::max(residual, static_cast<double>(result.residual_m));
    benchmark::DoNotOptimize(result.q.data());
  }
  state.counters["worst_residual_mm"] = 1000.0 * residual;
}

void BM_ik_step_fingertips_only(benchmark::State& state) { run_ik_step(state, hudor::retarget::DampedLeastSquaresIk<Robot>()); }

void BM_ik_step_table_clearance(benchmark::State& state) {
  run_ik_step(state, hudor::retarget::TableClearanceIk<Robot>(Table::halfspace({0, 0, 1}, 0.0)));
}

}  // namespace

BENCHMARK(BM_distances_exact)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_distances_cutoff_2cm)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_distance_jacobians_cutoff_2cm)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_constraint_rows_8_margin_1cm)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ik_step_fingertips_only)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ik_step_table_clearance)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
