#pragma once
// The settings of a training run (run.json beside its checkpoint), shared by hudor-train, which
// writes them, and hudor-eval, which rebuilds the same policy to load the checkpoint into.

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "hudor/pipeline/error.hpp"
#include "hudor/pipeline/rewarders.hpp"
#include "hudor/policy/residual_policy.hpp"
#include "hudor/sim/task_description.hpp"

namespace hudor::apps {

struct RunConfig {
  std::string task;
  pipeline::RewardKind reward = pipeline::RewardKind::hudor;
  std::uint64_t seed = 0;
  int explore_episodes = 10;  ///< episodes of pure exploration (no updates) before learning starts
  /// Learner updates at each due step (DrqV2Config::updates_per_step; the reference: 1). 4 here:
  /// at 1 the music box run learned (17/20 successes in episodes 141-160) and collapsed (0/20 in
  /// 181-200); at 4 it held 14/20 (docs/results.md).
  int updates_per_step = 4;
  /// ResidualPolicyConfig::terminal_episode_end: "terminal" or "bootstrap" (the reference's) at an
  /// episode's end.
  bool terminal_episode_end = false;
  bool spatial_offset = true; ///< targets shifted by the detected object's offset from the demonstration's
  bool fixed_start = false;   ///< train from the demonstration's own object start only
  int grid_size = 50;

  [[nodiscard]] nlohmann::json to_json() const {
    return {{"format", "hudor-run"}, {"version", 1}, {"task", task}, {"reward", pipeline::reward_name(reward)}, {"seed", seed},
            {"explore_episodes", explore_episodes}, {"updates_per_step", updates_per_step},
            {"episode_end", terminal_episode_end ? "terminal" : "bootstrap"}, {"spatial_offset", spatial_offset}, {"fixed_start", fixed_start},
            {"grid_size", grid_size}};
  }
  void write(const std::filesystem::path& path) const {
    std::ofstream out(path);
    out << to_json().dump(2) << "\n";
    if (!out) throw pipeline::PipelineError(path.string() + ": cannot write");
  }
  [[nodiscard]] static RunConfig read(const std::filesystem::path& path) {
    std::ifstream in(path);
    if (!in) throw pipeline::PipelineError(path.string() + ": cannot open (not a hudor-train output directory?)");
    RunConfig c;
    try {
      const nlohmann::json j = nlohmann::json::parse(in);
      if (j.at("format").get<std::string>() != "hudor-run") throw pipeline::PipelineError(path.string() + ": field 'format' is not hudor-run");
      if (j.at("version").get<int>() != 1) throw pipeline::PipelineError(path.string() + ": field 'version' is not 1");
      c.task = j.at("task").get<std::string>();
      c.reward = pipeline::parse_reward_kind(j.at("reward").get<std::string>());
      c.seed = j.at("seed").get<std::uint64_t>();
      c.explore_episodes = j.at("explore_episodes").get<int>();
      c.updates_per_step = j.value("updates_per_step", 1);  // absent in runs from before the setting: 1
      const std::string end = j.value("episode_end", std::string("bootstrap"));  // absent in earlier runs: bootstrap
      if (end != "terminal" && end != "bootstrap")
        throw pipeline::PipelineError(path.string() + ": field 'episode_end' is '" + end + "', not terminal or bootstrap");
      c.terminal_episode_end = end == "terminal";
      c.spatial_offset = j.at("spatial_offset").get<bool>();
      c.fixed_start = j.at("fixed_start").get<bool>();
      c.grid_size = j.at("grid_size").get<int>();
    } catch (const nlohmann::json::exception& e) {
      throw pipeline::PipelineError(path.string() + ": " + e.what());
    }
    return c;
  }
  /// The first setting in which other differs (empty if none): a resumed run must match.
  [[nodiscard]] std::string difference(const RunConfig& other) const {
    const nlohmann::json a = to_json(), b = other.to_json();
    for (const auto& [key, value] : a.items())
      if (b.at(key) != value) return key + " (" + value.dump() + " vs " + b.at(key).dump() + ")";
    return {};
  }
};

/// The residual policy of a run: the task's exploration mask and residual limit, the reference's
/// DrQ-v2 settings, and exploration for the first explore_episodes episodes of steps actions each.
[[nodiscard]] inline policy::ResidualPolicyConfig policy_config(const sim::TaskDescription& task, const RunConfig& run, int actions_per_episode) {
  policy::ResidualPolicyConfig c;
  for (int i = 0; i < 12; ++i) c.exploration_mask[static_cast<std::size_t>(i)] = task.exploration_mask[i] != 0.0;
  c.residual_limit_m = task.residual_limit_m;
  c.max_episode_steps = task.max_episode_steps;
  c.ou_start = policy::OuStart::stationary;  // each exploring episode holds an offset (policy/exploration.hpp)
  c.learner.seed = run.seed + 1;
  c.learner.updates_per_step = run.updates_per_step;
  c.terminal_episode_end = run.terminal_episode_end;
  const std::int64_t explore = static_cast<std::int64_t>(run.explore_episodes) * actions_per_episode;
  c.learner.num_expl_steps = explore;
  c.learner.num_seed_steps = explore;
  c.learner.obs_stats_steps = std::max<std::int64_t>(explore, 1);
  return c;
}

/// Learning episodes over which hudor-train averages the training reward to keep its best policy
/// (pipeline/checkpoint_selection.hpp).
inline constexpr int k_selection_window = 25;

/// best.json beside best_checkpoint.bin: the episode of the kept policy and how it was chosen
/// (window 0: no full window of learning episodes, the run's last policy).
inline void write_best(const std::filesystem::path& path, int episode, double mean_reward, int window) {
  const nlohmann::json j = {{"format", "hudor-best"}, {"version", 1}, {"episode", episode},
                            {"selected_by", window > 0 ? "the highest mean training reward over a window of learning episodes" : "last (no full window of learning episodes)"},
                            {"window", window}, {"window_mean_reward", mean_reward}};
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << j.dump(2) << "\n";
    if (!out) throw pipeline::PipelineError(tmp.string() + ": cannot write");
  }
  std::filesystem::rename(tmp, path);
}

/// The object start of training episode `episode` (1-based) of a run: reproducible from the seed.
[[nodiscard]] inline std::uint64_t training_start_seed(std::uint64_t seed, int episode) {
  std::uint64_t z = seed * 0x9E3779B97F4A7C15ULL + static_cast<std::uint64_t>(episode) * 0xBF58476D1CE4E5B9ULL + 0x94D049BB133111EBULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/// The evaluation protocol's object starts: seeds k_eval_seed + i, i = 0 .. configs-1 (never used in training).
inline constexpr std::uint64_t k_eval_seed = 1000;

}  // namespace hudor::apps
