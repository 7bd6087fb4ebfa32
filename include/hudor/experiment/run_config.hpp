#pragma once
// The settings of a training run (run.json beside its checkpoint): written by hudor-train, matched
// by a resumed run, read by hudor-eval to rebuild the same policy and reward. Besides the settings it
// records the identity of what the run learnt from, by content hash: the demonstration (its files,
// the frames included), the task description file and the robot's URDF, so that a resume or an
// evaluation with another demonstration is refused instead of silently mixing two.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "hudor/core/arguments.hpp"
#include "hudor/core/files.hpp"
#include "hudor/core/random.hpp"
#include "hudor/experiment/error.hpp"
#include "hudor/experiment/start_sets.hpp"
#include "hudor/pipeline/checkpoint_selection.hpp"
#include "hudor/pipeline/rewarders.hpp"
#include "hudor/policy/residual_policy.hpp"
#include "hudor/retarget/demonstration.hpp"
#include "hudor/sim/task_description.hpp"
#include "hudor/tracking/point_tracks.hpp"

namespace hudor::experiment {

/// The files a demonstration consists of (those load_demonstration reads, its frames, and a
/// simulated one's simulation.json), relative to its folder.
[[nodiscard]] inline std::vector<std::filesystem::path> demonstration_files(const std::filesystem::path& dir,
                                                                             const retarget::Demonstration& demo) {
  using Files = retarget::DemonstrationFiles;
  std::vector<std::filesystem::path> files{Files::manifest, Files::fingertips, Files::frame_timestamps, Files::camera, Files::calibration};
  for (const char* optional : {Files::table_marker, "simulation.json"})
    if (std::filesystem::exists(dir / optional)) files.emplace_back(optional);
  if (demo.frames.source == retarget::FrameSource::video) {
    files.push_back(demo.frames.path);
  } else {
    for (int k = 0; k < demo.frames.size(); ++k) files.push_back(demo.frames.path / retarget::image_frame_name(k, demo.frames.image_extension));
  }
  return files;
}

/// The content hash of a demonstration folder (16 hex digits): the same files give the same hash
/// wherever the folder is. Throws ExperimentError naming a file that cannot be read.
[[nodiscard]] inline std::string demonstration_hash(const std::filesystem::path& dir, const retarget::Demonstration& demo) {
  return content_hash<ExperimentError>(dir, demonstration_files(dir, demo));
}

/// The content hash of one file (a task description, a URDF).
[[nodiscard]] inline std::string file_hash(const std::filesystem::path& file) {
  return content_hash<ExperimentError>(file.parent_path(), {file.filename()});
}

/// The episode-end vocabulary of run.json's 'episode_end' and hudor-train --episode-end: true for
/// "terminal", false for "bootstrap", nullopt for anything else.
[[nodiscard]] inline std::optional<bool> parse_terminal_episode_end(const std::string& word) {
  if (word == "terminal") return true;
  if (word == "bootstrap") return false;
  return std::nullopt;
}

/// run.json 'exploration_noise' (hudor-train --exploration-noise): "shared" is
/// ResidualPolicyConfig::shared_exploration, "per_axis" the reference's.
[[nodiscard]] inline const char* exploration_noise_name(bool shared) { return shared ? "shared" : "per_axis"; }
[[nodiscard]] inline std::optional<bool> parse_exploration_noise(const std::string& word) {
  if (word == "shared") return true;
  if (word == "per_axis") return false;
  return std::nullopt;
}

/// The residual policies a run can learn (run.json 'policy', hudor-train --policy).
enum class PolicyVariant {
  per_step,  ///< the paper's: a correction of each explored fingertip axis at every 5 Hz step
  /// The variant `<reward>_held` (e.g. hudor_held): one correction per axis (x, y, z) shared by the
  /// explored fingertips, chosen from the episode's first observation and held through the episode
  /// (ResidualPolicyConfig::shared_axes, and action_repeat of a whole episode), by default with 16
  /// learner updates per decision and terminal episode ends (nothing follows its one decision).
  held
};

[[nodiscard]] inline std::string policy_variant_name(PolicyVariant v) { return v == PolicyVariant::held ? "held" : "per_step"; }
[[nodiscard]] inline std::optional<PolicyVariant> parse_policy_variant(const std::string& word) {
  if (word == "per_step") return PolicyVariant::per_step;
  if (word == "held") return PolicyVariant::held;
  return std::nullopt;
}

struct RunConfig {
  static constexpr int k_version = 2;

  std::string task;
  pipeline::RewardKind reward = pipeline::RewardKind::hudor;
  PolicyVariant policy = PolicyVariant::per_step;
  std::uint64_t seed = 0;
  int explore_episodes = 10;  ///< episodes of pure exploration (no updates) before learning starts
  /// Learner updates at each due step (DrqV2Config::updates_per_step; the reference: 1). 4 here:
  /// at 1 the music box run learned (17/20 successes in episodes 141-160) and collapsed (0/20 in
  /// 181-200); at 4 it held 14/20 (docs/results.md).
  int updates_per_step = 4;
  /// ResidualPolicyConfig::terminal_episode_end: run.json 'episode_end' "terminal" (the default:
  /// nothing follows the replayed demonstration's end), or "bootstrap" (the reference's, DrQ-v2's
  /// time-limit convention). Chosen with shared_exploration on dev starts (docs/sim_tasks_gap.md,
  /// deviation 19).
  bool terminal_episode_end = true;
  /// DrqV2Config::actor_smoothness: the weight of the actor's temporal smoothness term (0: the
  /// reference's learner).
  double actor_smoothness = 0.0;
  /// DrqV2Config::critic_warmup_updates: critic-only updates on the exploring episodes before the
  /// actor's first update (hudor-train --critic-warmup; 0: none, the reference's learner).
  int critic_warmup_updates = 0;
  /// DrqV2Config::actor_residual_penalty: the weight of the actor's residual-magnitude term
  /// (hudor-train --residual-penalty; 0: none, the reference's learner).
  double residual_penalty = 0.0;
  /// ResidualPolicyConfig::shared_exploration: run.json 'exploration_noise' "shared" (the default:
  /// the exploring episodes shift the explored fingertips together) or "per_axis" (the reference's:
  /// one OU process per fingertip axis). hudor-train --exploration-noise. Chosen with the terminal
  /// episode end on dev starts (docs/sim_tasks_gap.md, deviation 19).
  bool shared_exploration = true;
  /// Validation (pipeline::ValidationSelector): at the exploring episodes' end and after every
  /// validate_every learning episodes the policy's mean action plays validate_episodes episodes on dev starts 0, 1, .. (start_sets.hpp),
  /// logged in validation.csv, and best_checkpoint.bin is the policy with
  /// the highest mean reward there. 0 (the default): the kept policy ends the best window of
  /// training rewards. Off by default because, measured on the card at demonstration seeds 0 and 1
  /// (docs/results.md), the validation reward chose no better policy than the window (2 and 1 of 10
  /// evaluation starts against the window's 2 and 8): one episode's reward varies with the start
  /// more than between policies. The reference evaluates every 20 episodes on 20.
  int validate_every = 0;
  int validate_episodes = 10;
  /// Which validated policy replaces the kept one (pipeline::ValidationRule; run.json
  /// 'validation_rule', absent in earlier runs: highest_mean; hudor-train --validation-rule).
  pipeline::ValidationRule validation_rule = pipeline::ValidationRule::highest_mean;
  /// The base correction (hudor-train --base-correction RUNS/constant/gap.json; run.json
  /// 'base_correction_m', null for none): a constant correction of the fingertip targets on the
  /// task's exploration mask (robot base frame, m) that every episode of the run, and its
  /// evaluation, adds below the residual, so that the residual corrects the replay plus the
  /// constant method's correction (the one with the highest HuDOR reward on hudor-gap's dev grid)
  /// instead of the bare replay: a policy with zero output plays the `constant` row.
  /// docs/sim_tasks_gap.md, deviation 21. base_correction_episodes: the grid's replays, the run's
  /// budget beside its own episodes.
  std::optional<Eigen::Vector3d> base_correction_m;
  int base_correction_episodes = 0;
  bool spatial_offset = true; ///< targets shifted by the detected object's offset from the demonstration's
  bool fixed_start = false;   ///< train from the demonstration's own object start only
  int grid_size = tracking::k_default_grid_size;
  /// Environments played in parallel (hudor-train --envs; experiment/training.hpp's rounds): N
  /// episodes a round from the same policy, learnt from in episode order. 1: one after another.
  int envs = 1;
  /// Where the run's episodes are played: "sim" (the task's MuJoCo scene) or "ros" (a robot through
  /// the ROS bridge, judged by its operator); a resume must play where the run started.
  std::string environment = "sim";
  std::string demo_hash;      ///< demonstration_hash of the demonstration (empty in version 1 files)
  std::string task_hash;      ///< file_hash of the task description
  std::string robot_hash;     ///< file_hash of the robot's URDF
  std::string demo_dir;       ///< where the demonstration was (informational: a moved copy is the same demonstration)
  int version = k_version;    ///< of the file read (1: written before the hashes were recorded)

  [[nodiscard]] nlohmann::json to_json() const {
    return {{"format", "hudor-run"}, {"version", k_version}, {"task", task}, {"reward", pipeline::reward_name(reward)},
            {"policy", policy_variant_name(policy)}, {"seed", seed},
            {"explore_episodes", explore_episodes}, {"updates_per_step", updates_per_step},
            {"episode_end", terminal_episode_end ? "terminal" : "bootstrap"}, {"actor_smoothness", actor_smoothness},
            {"critic_warmup_updates", critic_warmup_updates}, {"residual_penalty", residual_penalty},
            {"exploration_noise", exploration_noise_name(shared_exploration)}, {"validate_every", validate_every},
            {"validate_episodes", validate_episodes}, {"validation_rule", pipeline::validation_rule_name(validation_rule)},
            {"base_correction_m", base_correction_m ? nlohmann::json{base_correction_m->x(), base_correction_m->y(), base_correction_m->z()} : nlohmann::json()},
            {"base_correction_episodes", base_correction_episodes}, {"spatial_offset", spatial_offset}, {"fixed_start", fixed_start},
            {"grid_size", grid_size}, {"envs", envs}, {"environment", environment}, {"demo_hash", demo_hash}, {"task_hash", task_hash}, {"robot_hash", robot_hash},
            {"demo_dir", demo_dir}};
  }
  /// Writes path atomically (a kill leaves the old file or the new one).
  void write(const std::filesystem::path& path) const { write_file_atomically<ExperimentError>(path, to_json().dump(2) + "\n"); }

  /// Reads a run.json of version 1 or 2; throws ExperimentError naming the file and the field.
  [[nodiscard]] static RunConfig read(const std::filesystem::path& path) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw ExperimentError(path.string() + ": missing (not a hudor-train output folder?)");
    const std::string text = read_file<ExperimentError>(path);
    RunConfig c;
    const auto field = [&](const nlohmann::json& j, const char* key) -> const nlohmann::json& {
      if (!j.is_object() || !j.contains(key)) throw ExperimentError(path.string() + ": missing field '" + key + "'");
      return j.at(key);
    };
    try {
      const nlohmann::json j = nlohmann::json::parse(text);
      if (field(j, "format") != "hudor-run") throw ExperimentError(path.string() + ": field 'format' is not \"hudor-run\"");
      const nlohmann::json& version = field(j, "version");
      if (version != 1 && version != 2) throw ExperimentError(path.string() + ": field 'version' = " + version.dump() + " is not 1 or 2");
      c.version = version.get<int>();
      c.task = field(j, "task").get<std::string>();
      c.reward = pipeline::parse_reward_kind(field(j, "reward").get<std::string>());
      const std::string policy = j.value("policy", std::string("per_step"));  // absent in earlier runs: the task file's policy
      const std::optional<PolicyVariant> variant = parse_policy_variant(policy);
      if (!variant) throw ExperimentError(path.string() + ": field 'policy' is '" + policy + "', not per_step or held");
      c.policy = *variant;
      c.seed = field(j, "seed").get<std::uint64_t>();
      c.explore_episodes = field(j, "explore_episodes").get<int>();
      c.updates_per_step = j.value("updates_per_step", 1);  // absent in runs from before the setting: 1
      const std::string end = j.value("episode_end", std::string("bootstrap"));  // absent in earlier runs: bootstrap
      const std::optional<bool> terminal = parse_terminal_episode_end(end);
      if (!terminal) throw ExperimentError(path.string() + ": field 'episode_end' is '" + end + "', not terminal or bootstrap");
      c.terminal_episode_end = *terminal;
      c.actor_smoothness = j.value("actor_smoothness", 0.0);  // absent in earlier runs: none
      if (!(c.actor_smoothness >= 0.0) || !std::isfinite(c.actor_smoothness))
        throw ExperimentError(path.string() + ": field 'actor_smoothness' = " + std::to_string(c.actor_smoothness) + " is not finite and non-negative");
      c.critic_warmup_updates = j.value("critic_warmup_updates", 0);  // absent in earlier runs: none
      if (c.critic_warmup_updates < 0)
        throw ExperimentError(path.string() + ": field 'critic_warmup_updates' = " + std::to_string(c.critic_warmup_updates) + " is negative");
      c.residual_penalty = j.value("residual_penalty", 0.0);  // absent in earlier runs: none
      if (!(c.residual_penalty >= 0.0) || !std::isfinite(c.residual_penalty))
        throw ExperimentError(path.string() + ": field 'residual_penalty' = " + std::to_string(c.residual_penalty) + " is not finite and non-negative");
      const std::string noise = j.value("exploration_noise", std::string("per_axis"));  // absent in earlier runs: the reference's
      const std::optional<bool> shared = parse_exploration_noise(noise);
      if (!shared) throw ExperimentError(path.string() + ": field 'exploration_noise' is '" + noise + "', not per_axis or shared");
      c.shared_exploration = *shared;
      c.validate_every = j.value("validate_every", 0);  // absent in earlier runs: no validation
      c.validate_episodes = j.value("validate_episodes", 0);
      if (c.validate_every < 0 || (c.validate_every > 0 && c.validate_episodes < 1))
        throw ExperimentError(path.string() + ": field 'validate_every' = " + std::to_string(c.validate_every) + " with 'validate_episodes' = " +
                              std::to_string(c.validate_episodes) + ": validation needs every >= 1 and at least 1 episode, or every = 0");
      const std::string rule = j.value("validation_rule", std::string("highest_mean"));  // absent in earlier runs: the highest mean
      const std::optional<pipeline::ValidationRule> parsed_rule = pipeline::parse_validation_rule(rule);
      if (!parsed_rule) throw ExperimentError(path.string() + ": field 'validation_rule' is '" + rule + "', not highest_mean or significant_gain");
      c.validation_rule = *parsed_rule;
      if (j.contains("base_correction_m") && !j["base_correction_m"].is_null()) {  // absent in earlier runs: none
        const nlohmann::json& b = j["base_correction_m"];
        if (!b.is_array() || b.size() != 3 || !std::all_of(b.begin(), b.end(), [](const nlohmann::json& v) { return v.is_number() && std::isfinite(v.get<double>()); }))
          throw ExperimentError(path.string() + ": field 'base_correction_m' = " + b.dump() + " is not null or 3 finite numbers");
        c.base_correction_m = Eigen::Vector3d(b[0].get<double>(), b[1].get<double>(), b[2].get<double>());
      }
      c.base_correction_episodes = j.value("base_correction_episodes", 0);
      if (c.base_correction_episodes < 0)
        throw ExperimentError(path.string() + ": field 'base_correction_episodes' = " + std::to_string(c.base_correction_episodes) + " is negative");
      c.spatial_offset = field(j, "spatial_offset").get<bool>();
      c.fixed_start = field(j, "fixed_start").get<bool>();
      c.grid_size = field(j, "grid_size").get<int>();
      c.envs = j.value("envs", 1);  // absent in earlier runs: one environment
      if (c.envs < 1 || c.envs > SizeBounds::envs)
        throw ExperimentError(path.string() + ": field 'envs' = " + std::to_string(c.envs) + " is not in [1, " + std::to_string(SizeBounds::envs) + "]");
      c.environment = j.value("environment", std::string("sim"));  // absent in runs from before the robot apps: the simulator
      if (c.environment != "sim" && c.environment != "ros")
        throw ExperimentError(path.string() + ": field 'environment' = '" + c.environment + "' is not sim or ros");
      if (c.version >= 2) {
        c.demo_hash = field(j, "demo_hash").get<std::string>();
        c.task_hash = field(j, "task_hash").get<std::string>();
        c.robot_hash = field(j, "robot_hash").get<std::string>();
        c.demo_dir = field(j, "demo_dir").get<std::string>();
      }
    } catch (const nlohmann::json::exception& e) {
      throw ExperimentError(path.string() + ": " + e.what());
    } catch (const pipeline::PipelineError& e) {
      throw ExperimentError(path.string() + ": field 'reward': " + e.what());
    }
    return c;
  }

  /// The first setting or identity in which other differs (empty if none): what a resumed run must
  /// match. The demonstration's folder may differ (a moved copy hashes alike).
  [[nodiscard]] std::string difference(const RunConfig& other) const {
    nlohmann::json a = to_json(), b = other.to_json();
    a.erase("demo_dir");
    for (const auto& [key, value] : a.items())
      if (b.at(key) != value) return key + " (" + value.dump() + " vs " + b.at(key).dump() + ")";
    return {};
  }
};

/// The name of a run's method in hudor-eval and in a runs folder: the reward's, with "_held" for
/// the held variant (hudor, hudor_held, point_ot, ...).
[[nodiscard]] inline std::string method_name(pipeline::RewardKind reward, PolicyVariant policy) {
  return std::string(pipeline::reward_name(reward)) + (policy == PolicyVariant::held ? "_held" : "");
}
[[nodiscard]] inline std::string method_name(const RunConfig& run) { return method_name(run.reward, run.policy); }

/// Training defaults for the settings the caller did not give (hudor-train: the flags
/// --updates-per-step, --episode-end): the held variant's (16 updates per decision, terminal ends),
/// then a task file's optional 'training' section (sim::TaskDescription).
inline void apply_task_training_defaults(RunConfig& run, const sim::TaskDescription& task, bool updates_given, bool episode_end_given) {
  if (run.policy == PolicyVariant::held) {
    if (!updates_given) run.updates_per_step = 16;
    if (!episode_end_given) run.terminal_episode_end = true;
  }
  if (task.updates_per_step && !updates_given) run.updates_per_step = *task.updates_per_step;
  if (task.terminal_episode_end && !episode_end_given) run.terminal_episode_end = *task.terminal_episode_end;
}

/// The residual policy of a run: the exploration mask (the task's, on the robot's fingertips:
/// TaskSession::exploration_mask) and residual limit, the reference's DrQ-v2 settings, and
/// exploration for the first explore_episodes episodes of actions_per_episode control steps each
/// (an action repeat makes them fewer decisions: the task file's, or the held variant's one per
/// episode).
template <int Tips>
[[nodiscard]] policy::ResidualPolicyConfig<Tips> policy_config(const sim::TaskDescription& task, const Eigen::Matrix<double, 3 * Tips, 1>& mask,
                                                                const RunConfig& run, int actions_per_episode) {
  policy::ResidualPolicyConfig<Tips> c;
  for (int i = 0; i < 3 * Tips; ++i) c.exploration_mask[static_cast<std::size_t>(i)] = mask[i] != 0.0;
  c.residual_limit_m = task.residual_limit_m;
  c.max_episode_steps = task.max_episode_steps;
  c.ou_start = policy::OuStart::stationary;  // each exploring episode holds an offset (policy/exploration.hpp)
  c.learner.seed = run.seed + 1;
  c.learner.updates_per_step = run.updates_per_step;
  c.learner.actor_smoothness = run.actor_smoothness;
  c.learner.critic_warmup_updates = run.critic_warmup_updates;
  c.learner.actor_residual_penalty = run.residual_penalty;
  c.learner.zero_initial_actor = run.base_correction_m.has_value();  // the untrained policy plays the base (deviation 21)
  c.terminal_episode_end = run.terminal_episode_end;
  const bool held = run.policy == PolicyVariant::held;
  c.action_repeat = held ? std::max(1, actions_per_episode) : task.action_repeat;
  c.shared_axes = held || task.shared_axes;
  c.shared_exploration = run.shared_exploration && !c.shared_axes;  // shared axes explore shared already
  const std::int64_t explore = static_cast<std::int64_t>(run.explore_episodes) * policy::decisions_in(actions_per_episode, c.action_repeat);
  c.learner.num_expl_steps = explore;
  // With a base (a zero-initialised actor) the first update follows the exploring episodes' last
  // step, so that the validation at their end plays the untrained policy, the base alone.
  c.learner.num_seed_steps = c.learner.zero_initial_actor ? explore + 1 : explore;
  c.learner.obs_stats_steps = std::max<std::int64_t>(explore, 1);
  return c;
}

/// Learning episodes over which hudor-train averages the training reward to keep its best policy
/// (pipeline/checkpoint_selection.hpp).
inline constexpr int k_selection_window = 25;

/// best.json beside best_checkpoint.bin: the episode of the kept policy and how it was chosen
/// (`selection`: selected_by and its figures, KeptPolicy::selection()). Written atomically.
inline void write_best(const std::filesystem::path& path, int episode, const nlohmann::json& selection) {
  nlohmann::json j = {{"format", "hudor-best"}, {"version", 1}, {"episode", episode}};
  j.update(selection);
  write_file_atomically<ExperimentError>(path, j.dump(2) + "\n");
}

}  // namespace hudor::experiment
