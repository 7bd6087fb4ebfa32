// Reward of one episode (T = 120 frames, N = 2,500 points) and Sinkhorn 100 x 100 with the cosine
// cost on the inputs of sinkhorn_pot.py, which times POT on the same problem; the machine's memory
// bandwidth (STREAM's copy and a read-only sum) at the raw tracks' size, which bounds the episode
// reward from raw tracks.
//   hudor-bench-reward [--benchmark_format=json]

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "hudor/reward/object_rewards.hpp"
#include "hudor/reward/ot_rewards.hpp"
#include "hudor/reward/sinkhorn.hpp"

namespace {

constexpr int k_frames = 120, k_points = 2500;

// How points are hidden: 10% at random in every frame (the worst case for the pass that takes hidden
// points out), or a hand covering a quarter of the object (a run of point indices, as a query grid
// orders them) from mid-episode on.
enum Occlusion : int { k_random = 0, k_hand = 1 };

// An object of N points sliding and turning over T frames.
template <class Scalar>
hudor::tracking::PointTracks<Scalar> episode(double turn_rad, double speed_px, unsigned seed,
                                             Occlusion occlusion = k_random) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 30.0);
  std::bernoulli_distribution hidden(0.1);
  hudor::tracking::PointTracks<Scalar> tracks(k_frames, k_points);
  Eigen::Matrix2Xd object(2, k_points);
  for (int n = 0; n < k_points; ++n) object.col(n) << normal(rng), normal(rng);
  for (int t = 0; t < k_frames; ++t) {
    const double a = turn_rad * t / k_frames, c = std::cos(a), s = std::sin(a);
    for (int n = 0; n < k_points; ++n) {
      const Eigen::Vector2d p = object.col(n);
      tracks.point(t, n) << static_cast<Scalar>(240 + speed_px * t + c * p.x() - s * p.y()),
          static_cast<Scalar>(240 - 0.5 * speed_px * t + s * p.x() + c * p.y());
      tracks.visible(t, n) = occlusion == k_random ? !hidden(rng) : !(t >= k_frames / 2 && n < k_points / 4);
    }
  }
  return tracks;
}

template <class Scalar>
void BM_ObjectMotion(benchmark::State& state) {
  const auto robot = episode<Scalar>(0.5, 1.0, 2, static_cast<Occlusion>(state.range(0)));
  hudor::reward::ObjectMotion<Scalar> motion(3, k_frames);
  hudor::reward::MotionWorkspace<Scalar> workspace(k_points);
  for (auto _ : state) {
    hudor::reward::object_motion(robot, hudor::reward::MotionOptions{}, workspace, motion);
    benchmark::DoNotOptimize(motion.data());
    benchmark::ClobberMemory();
  }
  state.counters["points/s"] =
      benchmark::Counter(static_cast<double>(k_frames) * k_points, benchmark::Counter::kIsIterationInvariantRate);
}

// The reward of one rollout: the robot's object motion from its tracks, then r_t against the
// precomputed human motion (the human video is fixed, its motion computed once).
template <class Scalar>
void BM_EpisodeReward(benchmark::State& state) {
  const auto human = hudor::reward::object_motion(episode<Scalar>(0.6, 1.2, 1));
  const auto robot = episode<Scalar>(0.5, 1.0, 2, static_cast<Occlusion>(state.range(0)));
  hudor::reward::RewardWorkspace<Scalar> workspace(k_frames, k_points);
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> rewards(k_frames);
  hudor::reward::RewardOptions options;
  options.rotation = true;
  for (auto _ : state) {
    const auto result = hudor::reward::episode_rewards(human, robot, hudor::reward::MotionOptions{}, options,
                                                       workspace, rewards);
    benchmark::DoNotOptimize(result);
    benchmark::DoNotOptimize(rewards.data());
    benchmark::ClobberMemory();
  }
}

template <class Scalar>
void BM_RewardFromMotion(benchmark::State& state) {
  const auto human = hudor::reward::object_motion(episode<Scalar>(0.6, 1.2, 1));
  const auto robot = hudor::reward::object_motion(episode<Scalar>(0.5, 1.0, 2));
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> rewards(k_frames);
  hudor::reward::RewardOptions options;
  options.rotation = true;
  for (auto _ : state) {
    hudor::reward::object_rewards(human, robot, options, rewards);
    benchmark::DoNotOptimize(rewards.data());
    benchmark::ClobberMemory();
  }
}

// The features sinkhorn_pot.py builds: x_i[k] = sin(1.3 i + 0.7 k) + 0.5 cos(0.37 i k),
// y_j[k] = cos(0.9 j + 0.4 k) + 0.5 sin(0.23 j k + 1), 100 x 512 each (ResNet-18's width).
Eigen::MatrixXd features(bool robot) {
  Eigen::MatrixXd f(100, 512);
  for (int i = 0; i < 100; ++i)
    for (int k = 0; k < 512; ++k)
      f(i, k) = robot ? std::sin(1.3 * i + 0.7 * k) + 0.5 * std::cos(0.37 * i * k)
                      : std::cos(0.9 * i + 0.4 * k) + 0.5 * std::sin(0.23 * i * k + 1.0);
  return f;
}

template <class Scalar>
void BM_Sinkhorn100Cosine(benchmark::State& state) {
  const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> cost =
      hudor::reward::cost_matrix(features(true), features(false), hudor::reward::Cost::cosine).cast<Scalar>();
  const Eigen::Matrix<Scalar, Eigen::Dynamic, 1> a = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>::Constant(100, Scalar(0.01));
  hudor::reward::SinkhornWorkspace<Scalar> workspace(100, 100);
  Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> plan(100, 100);
  hudor::reward::SinkhornResult result;
  for (auto _ : state) {
    result = hudor::reward::sinkhorn(a, a, cost, hudor::reward::SinkhornOptions{}, workspace, plan);
    benchmark::DoNotOptimize(plan.data());
    benchmark::ClobberMemory();
  }
  state.counters["iterations"] = result.iterations;
  state.counters["marginal_error"] = result.marginal_error;
}

// Sinkhorn's floor on the same problem: the two 100 x 100 kernel products of each of its 100
// iterations (K^T u, then K v, as sinkhorn does them), and the kernel's build (10,000 exp), which
// it does once here. Sinkhorn100Cosine less these two is its per-iteration bookkeeping.
template <class Scalar>
void BM_SinkhornKernelProducts100(benchmark::State& state) {
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> cost =
      hudor::reward::cost_matrix(features(true), features(false), hudor::reward::Cost::cosine).cast<Scalar>();
  hudor::reward::SinkhornWorkspace<Scalar> start(100, 100);
  start.alpha.setZero();
  for (Eigen::Index j = 0; j < 100; ++j) start.beta(j) = cost.col(j).minCoeff();
  hudor::reward::internal::rebuild_kernel(start, cost, Scalar(0.01));
  const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> kernel = start.kernel;
  Vector u = Vector::Constant(100, Scalar(0.01)), v = Vector::Constant(100, Scalar(1)), t_u(100), k_v(100);
  for (auto _ : state) {
    for (int it = 0; it < 100; ++it) {
      t_u.noalias() = kernel.transpose() * u;
      v(it) += t_u(it) * Scalar(1e-30);  // v depends on K^T u, u on K v, as in the iteration
      k_v.noalias() = kernel * v;
      u(it) += k_v(it) * Scalar(1e-30);
    }
    benchmark::DoNotOptimize(u.data());
    benchmark::ClobberMemory();
  }
}

template <class Scalar>
void BM_SinkhornKernelBuild100(benchmark::State& state) {
  const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> cost =
      hudor::reward::cost_matrix(features(true), features(false), hudor::reward::Cost::cosine).cast<Scalar>();
  hudor::reward::SinkhornWorkspace<Scalar> workspace(100, 100);
  workspace.alpha.setZero();  // sinkhorn's start: beta = the column minima of the cost
  for (Eigen::Index j = 0; j < 100; ++j) workspace.beta(j) = cost.col(j).minCoeff();
  for (auto _ : state) {
    hudor::reward::internal::rebuild_kernel(workspace, cost, Scalar(0.01));
    benchmark::DoNotOptimize(workspace.kernel.data());
    benchmark::ClobberMemory();
  }
}

// The whole FISH reward of one episode: cosine cost of 100 x 512 features, Sinkhorn, rewards.
void BM_ImageOtReward100(benchmark::State& state) {
  const Eigen::MatrixXd robot = features(true), human = features(false);
  hudor::reward::ImageOtWorkspace<double> workspace;
  Eigen::VectorXd rewards(100);
  for (auto _ : state) {
    hudor::reward::image_ot_rewards(robot, human, hudor::reward::ImageOtOptions{}, workspace, rewards);
    benchmark::DoNotOptimize(rewards.data());
    benchmark::ClobberMemory();
  }
}

// The bytes of the raw tracks the episode reward reads: T x N points of two floats (2.4 MB).
constexpr std::int64_t k_track_bytes = static_cast<std::int64_t>(2) * k_frames * k_points * sizeof(float);

// STREAM's copy kernel, b[i] = a[i] over `bytes` of floats: bytes_per_second counts the bytes
// read and written (STREAM's convention), at the tracks' size (in cache) and at 256 MiB (beyond it).
void BM_StreamCopy(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0)) / sizeof(float);
  std::vector<float> a(n, 1.0f), b(n, 0.0f);
  for (auto _ : state) {
    std::copy(a.begin(), a.end(), b.begin());
    benchmark::DoNotOptimize(b.data());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(2 * n * sizeof(float)));
}

// A read-only pass (the sum of `bytes` of floats), the access pattern of the episode reward, which
// reads its tracks once: bytes_per_second counts the bytes read.
void BM_StreamRead(benchmark::State& state) {
  const auto n = static_cast<Eigen::Index>(static_cast<std::size_t>(state.range(0)) / sizeof(float));
  const Eigen::ArrayXf a = Eigen::ArrayXf::Constant(n, 1.0f);
  for (auto _ : state) {
    float sum = a.sum();
    benchmark::DoNotOptimize(sum);
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(n) * static_cast<std::int64_t>(sizeof(float)));
}

}  // namespace

BENCHMARK(BM_StreamCopy)->ArgName("bytes")->Arg(k_track_bytes)->Arg(std::int64_t{256} << 20)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_StreamRead)->ArgName("bytes")->Arg(k_track_bytes)->Arg(std::int64_t{256} << 20)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ObjectMotion<float>)->ArgName("hand")->Arg(k_random)->Arg(k_hand)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ObjectMotion<double>)->ArgName("hand")->Arg(k_random)->Arg(k_hand)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_EpisodeReward<float>)->ArgName("hand")->Arg(k_random)->Arg(k_hand)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_EpisodeReward<double>)->ArgName("hand")->Arg(k_random)->Arg(k_hand)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RewardFromMotion<float>)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RewardFromMotion<double>)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Sinkhorn100Cosine<double>)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Sinkhorn100Cosine<float>)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SinkhornKernelProducts100<double>)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SinkhornKernelProducts100<float>)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SinkhornKernelBuild100<double>)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SinkhornKernelBuild100<float>)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ImageOtReward100)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
