#pragma once
// The learning side of HuDOR's online residual RL: after each rollout the episode's frames and
// object tracks are scored against the human reference (EpisodeRewarder), the rewards go to the
// residual policy's learner, and the run is checkpointed (policy, learner, replay buffer,
// exploration state and the reward scale, in one atomically written file), so that --resume
// continues a run exactly where its last checkpoint left it. Its logs are experiment/run_log.hpp.

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <iomanip>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "hudor/pipeline/error.hpp"
#include "hudor/pipeline/residual_rollout.hpp"
#include "hudor/pipeline/rewarders.hpp"
#include "hudor/policy/checkpoint.hpp"
#include "hudor/policy/residual_policy.hpp"

namespace hudor::pipeline {

/// One logged episode.
struct EpisodeSummary {
  int episode = 0;          ///< 1-based
  double reward = 0;        ///< the scaled episode total the learner saw
  double raw_reward = 0;    ///< before the automatic scale
  bool success = false;
  double measure = 0;       ///< the task's success measure
  int steps = 0;
  int ik_not_converged = 0;
  long refused = 0;
  RolloutTimes times;
  double reward_s = 0, learning_s = 0, episode_s = 0;
  double critic_loss = 0, actor_loss = 0;
  std::int64_t global_step = 0;
};

/// "1m05s" style durations for progress lines.
[[nodiscard]] inline std::string format_duration(double seconds) {
  const long s = static_cast<long>(std::lround(std::max(0.0, seconds)));
  std::ostringstream out;
  if (s >= 3600) out << s / 3600 << "h" << std::setw(2) << std::setfill('0') << (s % 3600) / 60 << "m";
  else if (s >= 60) out << s / 60 << "m" << std::setw(2) << std::setfill('0') << s % 60 << "s";
  else out << s << "s";
  return out.str();
}

/// What a run learned from, as its run.json records it: the task, the demonstration's content
/// hash and the robot model's (its URDF's content hash). Saved in the run's checkpoints; a
/// checkpoint of another is refused on load, naming the field. An empty field is not checked.
struct RunIdentity {
  std::string task, demo_hash, robot_hash;
};

/// The residual policy, the rewarder and the episode count of one run; Tips: the robot's
/// fingertips (RobotModel::num_tips).
template <int Tips>
class ResidualTrainer {
 public:
  using Policy = policy::ResidualPolicy<float, Tips>;

  ResidualTrainer(const typename Policy::Config& config, EpisodeRewarder rewarder)
      : policy_(config), rewarder_(std::move(rewarder)) {}

  [[nodiscard]] Policy& policy() { return policy_; }
  /// What this run learns from: written into its checkpoints and required of those it loads.
  void set_identity(RunIdentity identity) { identity_ = std::move(identity); }
  [[nodiscard]] const RunIdentity& identity() const { return identity_; }
  [[nodiscard]] const EpisodeRewarder& rewarder() const { return rewarder_; }
  [[nodiscard]] int episodes_done() const { return episodes_; }

  /// Scores a finished exploration rollout, hands it to the learner and returns its summary.
  template <RobotModel Robot>
    requires(Robot::num_tips == Tips)
  [[nodiscard]] EpisodeSummary learn(const RolloutRecord<Robot>& rollout, bool success, double measure, const std::string& what) {
    using Clock = std::chrono::steady_clock;
    EpisodeSummary s;
    s.episode = episodes_ + 1;
    s.success = success;
    s.measure = measure;
    s.steps = rollout.steps();
    s.ik_not_converged = rollout.ik_not_converged;
    s.refused = static_cast<long>(rollout.refusals.size());
    s.times = rollout.times;
    auto t0 = Clock::now();
    const EpisodeObservations observations{&rollout.frames, &rollout.tracks};
    const Eigen::VectorXd raw = rewarder_.raw_rewards(observations, what);
    Eigen::VectorXd scaled = raw;
    rewarder_.apply_scale(scaled);
    s.raw_reward = raw.tail(rollout.steps()).sum();
    s.reward = scaled.tail(rollout.steps()).sum();
    s.reward_s = seconds_since(t0);
    t0 = Clock::now();
    // Frame t's reward (t = 1 .. T-1) belongs to action t.
    const Eigen::VectorXd per_action = scaled.tail(rollout.steps());
    policy_.end_episode(per_action, rollout.observations.back(), false);
    s.learning_s = seconds_since(t0);
    s.critic_loss = policy_.learner().last_critic_loss();
    s.actor_loss = policy_.learner().last_actor_loss();
    s.global_step = policy_.global_step();
    ++episodes_;
    return s;
  }

  /// The scaled reward total of a rollout the learner does not see (a validation episode after the
  /// scale is fixed), on the same scale as the training episodes' EpisodeSummary::reward.
  template <RobotModel Robot>
  [[nodiscard]] double score(const RolloutRecord<Robot>& rollout, const std::string& what) const {
    const EpisodeObservations observations{&rollout.frames, &rollout.tracks};
    return rewarder_.raw_rewards(observations, what).tail(rollout.steps()).sum() * rewarder_.scaler().scale();
  }

  /// Writes the whole run state atomically (temp file, fsync, rename).
  void save_checkpoint(const std::filesystem::path& path) const {
    policy::CheckpointWriter w;
    // What the run learned from first: a checkpoint of another run is refused before anything else.
    w.text("trainer.task", identity_.task);
    w.text("trainer.demo_hash", identity_.demo_hash);
    w.text("trainer.robot_hash", identity_.robot_hash);
    policy_.save(w, "residual_policy");
    w.value("trainer.episodes", static_cast<std::int64_t>(episodes_));
    w.value("trainer.reward_kind", static_cast<std::int64_t>(rewarder_.kind()));
    w.value("trainer.scale_calibrated", static_cast<std::uint8_t>(rewarder_.scaler().calibrated()));
    w.value("trainer.scale", rewarder_.scaler().scale());
    w.write_file(path);
  }
  /// Loads a checkpoint written by save_checkpoint for the same reward and configuration, and of
  /// this run's identity (set_identity: its task, demonstration and robot); on any error throws
  /// (PolicyError or PipelineError naming the file and the field), changing nothing. A checkpoint
  /// written before checkpoints recorded their identity is refused, unless accept_unidentified
  /// (an evaluation, whose run.json was checked).
  void load_checkpoint(const std::filesystem::path& path, bool accept_unidentified = false) {
    policy::CheckpointReader r(path);
    if (!r.next_is("trainer.task")) {
      if (!accept_unidentified)
        throw r.error("trainer.task", "is missing: the checkpoint was written before checkpoints recorded their task, demonstration and robot, "
                                      "so whether it belongs to this run cannot be checked; start a new run");
    } else {
      const std::pair<const char*, const std::string*> fields[] = {
          {"trainer.task", &identity_.task}, {"trainer.demo_hash", &identity_.demo_hash}, {"trainer.robot_hash", &identity_.robot_hash}};
      for (const auto& [field, expected] : fields) {
        const std::string stored = r.text(field);
        if (!expected->empty() && stored != *expected)
          throw PipelineError(path.string() + ": field '" + field + "' = '" + printable(stored) + "', but this run's is '" + *expected +
                              "': the checkpoint belongs to a run of another " +
                              (std::string_view(field) == "trainer.task" ? "task" : std::string_view(field) == "trainer.demo_hash" ? "demonstration" : "robot"));
      }
    }
    Policy staged(policy_);
    staged.load(r, "residual_policy");
    const auto episodes = r.value<std::int64_t>("trainer.episodes");
    if (episodes < 0) throw r.error("trainer.episodes", "is negative");
    const auto kind = r.value<std::int64_t>("trainer.reward_kind");
    if (kind != static_cast<std::int64_t>(rewarder_.kind()))
      throw PipelineError(path.string() + ": field 'trainer.reward_kind' = " + std::to_string(kind) + ": the checkpoint was trained with another reward than " +
                          reward_name(rewarder_.kind()));
    const bool calibrated = r.value<std::uint8_t>("trainer.scale_calibrated") != 0;
    const double scale = r.value<double>("trainer.scale");
    if (!(scale > 0) || !std::isfinite(scale)) throw r.error("trainer.scale", "is " + std::to_string(scale));
    r.finish();
    policy_ = std::move(staged);
    episodes_ = static_cast<int>(episodes);
    rewarder_.restore_scale(calibrated, scale);
  }

 private:
  Policy policy_;
  EpisodeRewarder rewarder_;
  int episodes_ = 0;
  RunIdentity identity_;
};

}  // namespace hudor::pipeline
