// hudor-bench-sim: per task, one physics step of the full scene (JACO + Allegro, objects, the
// human hand's bodies; gravity-compensated position control) with each integrator, one rendered
// 480 x 480 frame (OSMesa, CPU), and one whole training episode of hudor-train
// (BM_TrainingEpisode/<task>/{reference,cheaper}: the replay plus the policy's residual, rendering,
// tracking, the HuDOR reward and the learner's updates; before and after issue 27).
// Run: hudor-bench-sim [--benchmark_format=json] (docs/performance.md)
#include <benchmark/benchmark.h>

#include <time.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "hudor/experiment/sim_session.hpp"
#include "hudor/experiment/training.hpp"
#include "hudor/sim/human_demo.hpp"
#include "hudor/robots/jaco_allegro.hpp"
#include "hudor/robots/hand_traits.hpp"

namespace {

using Robot = hudor::robots::JacoAllegro;
using Env = hudor::sim::MujocoEnvironment<Robot>;
namespace ex = hudor::experiment;
namespace pl = hudor::pipeline;

const std::filesystem::path k_source = HUDOR_SOURCE_DIR;
const std::filesystem::path k_work = HUDOR_BENCH_WORK_DIR;

struct TaskBench {
  std::unique_ptr<hudor::sim::SimTask> task;
  std::unique_ptr<Env> env;
  explicit TaskBench(const std::string& name, hudor::sim::SceneOptions::Integrator integrator = {}) {
    task = hudor::sim::make_task(hudor::sim::load_task_description(k_source / "tasks" / (name + ".json")));
    hudor::sim::MujocoEnvOptions options;
    options.scene.integrator = integrator;
    options.scene.robot_urdf = k_source / "robots" / "jaco_allegro.urdf";
    options.scene.work_dir = k_work / (name + (integrator == hudor::sim::SceneOptions::Integrator::implicit ? "_implicit" : ""));
    env = std::make_unique<Env>(options, task->scene_content());
    hudor::SplitMix64 rng(1);
    env->reset({Env::default_home_configuration(), task->sample_initial_objects(rng)});
  }
};

// integrator: the default (semi-implicit Euler) or implicit, the integrator before issue 27.
void physics_step(benchmark::State& state, const std::string& name, hudor::sim::SceneOptions::Integrator integrator) {
  TaskBench bench(name, integrator);
  for (auto _ : state) bench.env->scene().step();
  state.counters["nv"] = bench.env->scene().model()->nv;
  state.counters["ngeom"] = bench.env->scene().model()->ngeom;
}

void render_frame(benchmark::State& state, const std::string& name) {
  TaskBench bench(name);
  hudor::env::RgbImage image;
  bench.env->render_now(image);  // creates the GL context outside the timing
  for (auto _ : state) {
    bench.env->render_now(image);
    benchmark::DoNotOptimize(image.data.data());
  }
  state.counters["pixels"] = image.width * image.height;
}

double process_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n == 0 ? 0.0 : n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// hudor-train's episode, as train() plays it: the task session from the task's simulated human
// demonstration (seed 0, written once under the bench's scratch folder), a HuDOR-reward trainer
// with the task file's training settings, and one exploring episode learning after the first
// (explore_episodes = 1; two warm-up episodes fill the replay buffer before the timing). Each
// iteration is a new training start; the counters are the medians over the iterations of the
// process's CPU time (every thread: OSMesa's included) and of the wall time, and the means of the
// episode's parts as hudor-train logs them. reference: the episode before issue 27 (MuJoCo's
// implicit integrator, the trackers' masks by hsv_in_range and the whole frame's closing), the
// same benchmark in the same run.
void training_episode(benchmark::State& state, const std::string& name, bool reference) {
  const std::filesystem::path dir = k_work / ("episode_" + name);
  const std::filesystem::path demo = dir / "demo";
  const auto description = hudor::sim::load_task_description(k_source / "tasks" / (name + ".json"));
  if (!std::filesystem::exists(demo / "simulation.json")) {
    std::filesystem::remove_all(demo);
    static_cast<void>(hudor::sim::make_human_demonstration<Robot>(description, k_source / "robots" / "jaco_allegro.urdf", demo, 0));
  }
  ex::TaskSessionOptions options;
  options.demo_dir = demo;
  options.tasks_dir = k_source / "tasks";
  options.robot_urdf = k_source / "robots" / "jaco_allegro.urdf";
  options.scene_dir = dir / (reference ? "scene_reference" : "scene");
  options.colour_table = !reference;
  hudor::sim::SceneOptions scene;
  if (reference) scene.integrator = hudor::sim::SceneOptions::Integrator::implicit;
  auto session = ex::make_sim_session<Robot>(options, scene);
  ex::RunConfig config;
  config.explore_episodes = 1;
  ex::apply_task_training_defaults(config, session.description(), false, false);
  pl::ResidualTrainer<Robot::num_tips> trainer(
      ex::policy_config<Robot::num_tips>(session.description(), session.exploration_mask(), config, session.steps() - 1),
      pl::EpisodeRewarder(config.reward, session.human_reference(), session.reward_settings()));
  int episode = 0;
  const auto play = [&] {
    ++episode;
    const auto objects = session.sample_objects(ex::train_start(config.seed, episode));
    const std::string what = "episode " + std::to_string(episode);
    const auto result = session.run(objects, &trainer.policy(), pl::ResidualMode::explore, config.spatial_offset, what);
    return trainer.learn(result.rollout, result.result.success, result.result.measure, what);
  };
  for (int k = 0; k < 2; ++k) static_cast<void>(play());
  std::vector<double> cpu_s, wall_s;
  pl::RolloutTimes sum;
  double reward_s = 0, learning_s = 0;
  int steps = 0;
  for (auto _ : state) {
    const double c0 = process_cpu_s();
    const auto w0 = std::chrono::steady_clock::now();
    const pl::EpisodeSummary s = play();
    wall_s.push_back(pl::seconds_since(w0));
    cpu_s.push_back(process_cpu_s() - c0);
    sum.physics_s += s.times.physics_s;
    sum.render_s += s.times.render_s;
    sum.tracking_s += s.times.tracking_s;
    sum.ik_s += s.times.ik_s;
    sum.policy_s += s.times.policy_s;
    reward_s += s.reward_s;
    learning_s += s.learning_s;
    steps = s.steps;
  }
  const double n = static_cast<double>(cpu_s.size());
  state.counters["median_cpu_s"] = median(cpu_s);
  state.counters["median_wall_s"] = median(wall_s);
  state.counters["physics_s"] = sum.physics_s / n;
  state.counters["render_s"] = sum.render_s / n;
  state.counters["tracking_s"] = sum.tracking_s / n;
  state.counters["ik_s"] = sum.ik_s / n;
  state.counters["policy_s"] = sum.policy_s / n;
  state.counters["reward_s"] = reward_s / n;
  state.counters["learning_s"] = learning_s / n;
  state.counters["steps"] = steps;
}

}  // namespace

int main(int argc, char** argv) {
  for (const char* name : hudor::sim::k_task_names) {
    for (const auto integrator : {hudor::sim::SceneOptions::Integrator::implicit, hudor::sim::SceneOptions::Integrator::euler})
      benchmark::RegisterBenchmark(
          (std::string("physics_step/") + name + (integrator == hudor::sim::SceneOptions::Integrator::euler ? "/euler" : "/implicit")).c_str(),
          physics_step, std::string(name), integrator)
          ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark((std::string("render_480x480/") + name).c_str(), render_frame, std::string(name))
        ->Unit(benchmark::kMillisecond)
        ->MeasureProcessCPUTime();
  }
  for (const char* name : hudor::sim::k_task_names)
    for (const bool reference : {true, false})
      benchmark::RegisterBenchmark((std::string("BM_TrainingEpisode/") + name + (reference ? "/reference" : "/cheaper")).c_str(),
                                   training_episode, std::string(name), reference)
          ->Unit(benchmark::kMillisecond)
          ->MeasureProcessCPUTime()
          ->Iterations(20);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
