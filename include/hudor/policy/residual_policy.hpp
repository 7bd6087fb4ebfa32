#pragma once
// HuDOR's residual policy: the robot replays the fingertip trajectory retargeted from the human
// video (a_r) and a DrQ-v2 actor learns a bounded correction on the axes the task's exploration
// mask selects:  a = a_r + mask * residual_limit * pi(obs),  |a - a_r| <= residual_limit always.
//
// Observation layout (k_residual_obs_dim = 29 values, in this order; the paper's observation, the
// robot's fingertips, the object's centroid and motion, then the replay's step, which the
// reference's actor also takes as its input beside the observation):
//   [ 0, 12) the robot's fingertip positions, FK of its measured joints, metres, robot base frame,
//            [index, middle, ring, thumb] x xyz
//   [12, 24) fingertip change ds, metres: the step the replay commands now (a_r,t - a_r,t-1)
//   [24, 26) object centroid, normalised image coordinates (x / width, y / height)
//   [26, 29) object motion: centroid translation x, y (normalised) and rotation term since the episode start
// The learner z-scores it with running statistics (DrqV2Config::normalize_observations).
//
// Rewards arrive at the end of an episode (HuDOR compares the whole object trajectory with the
// human's), so act() records the episode and end_episode(rewards) hands it to the learner.

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>

#include <Eigen/Core>

#include "hudor/policy/checkpoint.hpp"
#include "hudor/policy/drqv2.hpp"
#include "hudor/policy/error.hpp"
#include "hudor/policy/exploration.hpp"
#include "hudor/policy/rng.hpp"

namespace hudor::policy {

inline constexpr Eigen::Index k_residual_obs_dim = 29;

/// The inputs of one residual-policy step (see the layout above).
template <class Scalar>
struct ResidualObservation {
  Eigen::Matrix<Scalar, 12, 1> fingertips = Eigen::Matrix<Scalar, 12, 1>::Zero();        ///< measured (FK), m
  Eigen::Matrix<Scalar, 12, 1> fingertip_change = Eigen::Matrix<Scalar, 12, 1>::Zero();     ///< ds, m
  Eigen::Matrix<Scalar, 2, 1> object_centroid = Eigen::Matrix<Scalar, 2, 1>::Zero();        ///< normalised px
  Eigen::Matrix<Scalar, 3, 1> object_motion = Eigen::Matrix<Scalar, 3, 1>::Zero();          ///< trans x, y; rot

  /// The 29-value observation vector.
  [[nodiscard]] Eigen::Matrix<Scalar, k_residual_obs_dim, 1> vector() const {
    Eigen::Matrix<Scalar, k_residual_obs_dim, 1> v;
    v << fingertips, fingertip_change, object_centroid, object_motion;
    return v;
  }
};

/// How the residual explores during training.
enum class ResidualExploration {
  scheduled_ou,     ///< HuDOR's default: OU / 2 while exploring, then re-anchored OU every k steps
  truncated_normal  ///< plain DrQ-v2: uniform while exploring, then the schedule's Gaussian noise
};

struct ResidualPolicyConfig {
  /// The learner; obs_dim, action_dim and action_mask are set from this struct.
  DrqV2Config learner;
  ExplorationMask exploration_mask = k_card_sliding.exploration_mask;
  double residual_limit_m = k_card_sliding.residual_limit_m;  ///< per-axis bound of |a - a_r|, metres
  ResidualExploration exploration = ResidualExploration::scheduled_ou;
  double ou_theta = 0.15;
  double ou_dt = 0.01;
  OuStart ou_start = OuStart::zero;  ///< the reference's; training runs draw it (OuStart::stationary)
  Eigen::Index max_episode_steps = 120;  ///< the reference caps episodes at 120 steps
  /// Whether an episode's last transition ends the return (no bootstrap from the final
  /// observation). The reference bootstraps there, DrQ-v2's time-limit convention, so the critic's
  /// values drift towards reward / (1 - gamma); an episode of HuDOR replays a demonstration of
  /// fixed length and nothing follows its end, which terminal states.
  bool terminal_episode_end = false;

  /// A configuration for one of the paper's tasks.
  static ResidualPolicyConfig for_task(const TaskPreset& task) {
    ResidualPolicyConfig c;
    c.exploration_mask = task.exploration_mask;
    c.residual_limit_m = task.residual_limit_m;
    return c;
  }
};

template <class Scalar = float>
class ResidualPolicy {
 public:
  using Vector12 = Eigen::Matrix<Scalar, 12, 1>;

  explicit ResidualPolicy(const ResidualPolicyConfig& config)
      : config_(validated(config)), learner_(learner_config(config_)), mask_(mask_vector<Scalar>(config_.exploration_mask)),
        ou_(config_.residual_limit_m, config_.learner.num_expl_steps, config_.ou_theta, config_.ou_dt, config_.ou_start),
        episode_obs_(nn::Matrix<Scalar>::Zero(k_residual_obs_dim, config_.max_episode_steps + 1)),
        episode_action_(nn::Matrix<Scalar>::Zero(12, config_.max_episode_steps)) {
    explore_rng_.reseed(config_.learner.seed * 0x9E3779B97F4A7C15ULL + 3 * 0xD1B54A32D192ED03ULL);
  }

  [[nodiscard]] const ResidualPolicyConfig& config() const { return config_; }
  [[nodiscard]] DrqV2<Scalar>& learner() { return learner_; }
  [[nodiscard]] const DrqV2<Scalar>& learner() const { return learner_; }
  /// Steps taken in the current episode.
  [[nodiscard]] Eigen::Index episode_step() const { return episode_step_; }
  /// The global step: transitions learned from plus those of the current episode.
  [[nodiscard]] std::int64_t global_step() const { return learner_.step() + episode_step_; }
  /// Residuals the actor returned as NaN or infinite and that were replaced by zero.
  [[nodiscard]] std::int64_t nonfinite_residuals() const { return nonfinite_; }

  /// Starts an episode: resets the OU process and the episode record.
  void begin_episode() { episode_step_ = 0; }

  /// The residual (12, metres) for this step, mask * residual_limit * pi(obs), each within
  /// +-residual_limit_m: the caller commands a_r + residual. eval: the actor's mean, no
  /// exploration, nothing recorded. Throws PolicyError if the episode exceeds max_episode_steps.
  const Vector12& act(const ResidualObservation<Scalar>& observation, bool eval = false) {
    const auto obs = observation.vector();
    const auto limit = static_cast<Scalar>(config_.residual_limit_m);
    if (eval) {
      residual_ = limit * learner_.policy_mean(obs);
    } else {
      if (episode_step_ >= config_.max_episode_steps)
        throw PolicyError("ResidualPolicy: episode longer than ResidualPolicyConfig.max_episode_steps = " +
                          std::to_string(config_.max_episode_steps));
      // The learner's counters lag by the unlearned steps of this episode.
      const Vector12 pi = learner_.act(obs, false);
      residual_ = limit * pi;
      if (config_.exploration == ResidualExploration::scheduled_ou)
        residual_ = ou_.explore(residual_, global_step(), episode_step_, explore_rng_);
    }
    for (int i = 0; i < 12; ++i) {
      Scalar r = residual_[i];
      if (mask_[i] == Scalar(0)) {
        r = 0;
      } else if (!std::isfinite(r)) {
        r = 0;
        ++nonfinite_;
      }
      residual_[i] = std::clamp(r, -limit, limit);
    }
    if (!eval) {
      episode_obs_.col(episode_step_) = obs;
      episode_action_.col(episode_step_) = residual_ / limit;
      ++episode_step_;
    }
    return residual_;
  }

  /// The last residual (metres), a - a_r.
  [[nodiscard]] const Vector12& residual() const { return residual_; }

  /// Hands the recorded episode to the learner with one reward per step (rewards.size() must
  /// equal episode_step()); the learner runs its scheduled updates. final_observation follows
  /// the last action; terminal: do not bootstrap from it (HuDOR's episodes end on a time limit;
  /// ResidualPolicyConfig::terminal_episode_end makes every episode's end terminal).
  template <class Rewards>
  void end_episode(const Rewards& rewards, const ResidualObservation<Scalar>& final_observation, bool terminal = false) {
    terminal = terminal || config_.terminal_episode_end;
    const auto n = static_cast<Eigen::Index>(rewards.size());
    if (n != episode_step_)
      throw PolicyError("ResidualPolicy::end_episode: " + std::to_string(n) + " rewards for " +
                        std::to_string(episode_step_) + " steps");
    for (Eigen::Index t = 0; t < n; ++t)
      if (!std::isfinite(static_cast<double>(rewards[t])))
        throw PolicyError("ResidualPolicy::end_episode: reward[" + std::to_string(t) + "] is not finite");
    episode_obs_.col(n) = final_observation.vector();
    const Eigen::Index steps = episode_step_;
    episode_step_ = 0;
    for (Eigen::Index t = 0; t < steps; ++t)
      learner_.observe(episode_obs_.col(t), episode_action_.col(t), static_cast<double>(rewards[t]),
                       episode_obs_.col(t + 1), terminal && t + 1 == steps, t + 1 == steps);
  }

  void save(CheckpointWriter& w, const std::string& name) const {
    learner_.save(w, name + ".learner");
    w.value(name + ".episode_step", static_cast<std::int64_t>(episode_step_));
    w.value(name + ".nonfinite", nonfinite_);
    w.matrix(name + ".episode_obs", episode_obs_.leftCols(episode_step_));
    w.matrix(name + ".episode_action", episode_action_.leftCols(episode_step_));
    ou_.save(w, name + ".ou");
    w.rng(name + ".explore_rng", explore_rng_);
  }
  void load(CheckpointReader& r, const std::string& name) {
    learner_.load(r, name + ".learner");
    const auto steps = r.value<std::int64_t>(name + ".episode_step");
    if (steps < 0 || steps > config_.max_episode_steps)
      throw r.error(name + ".episode_step", "is " + std::to_string(steps) + ", outside [0, max_episode_steps]");
    nonfinite_ = r.value<std::int64_t>(name + ".nonfinite");
    nn::Matrix<Scalar> m;
    r.matrix(name + ".episode_obs", m, k_residual_obs_dim, steps);
    episode_obs_.leftCols(steps) = m;
    r.matrix(name + ".episode_action", m, 12, steps);
    episode_action_.leftCols(steps) = m;
    episode_step_ = steps;
    ou_.load(r, name + ".ou");
    r.rng(name + ".explore_rng", explore_rng_);
  }

  /// Writes the policy (learner, exploration state, unfinished episode) atomically.
  void save_checkpoint(const std::filesystem::path& path) const {
    CheckpointWriter w;
    save(w, "residual_policy");
    w.write_file(path);
  }
  /// Loads a checkpoint; on any error throws PolicyError and leaves this policy unchanged.
  void load_checkpoint(const std::filesystem::path& path) {
    CheckpointReader r(path);
    ResidualPolicy staged(*this);
    staged.load(r, "residual_policy");
    r.finish();
    *this = std::move(staged);
  }

 private:
  static ResidualPolicyConfig validated(const ResidualPolicyConfig& c) {
    if (!(c.residual_limit_m > 0) || !std::isfinite(c.residual_limit_m))
      throw PolicyError("ResidualPolicyConfig.residual_limit_m = " + std::to_string(c.residual_limit_m) + ": must be positive");
    if (c.max_episode_steps <= 0)
      throw PolicyError("ResidualPolicyConfig.max_episode_steps = " + std::to_string(c.max_episode_steps) + ": must be positive");
    if (!(c.ou_theta > 0) || !(c.ou_dt > 0))
      throw PolicyError("ResidualPolicyConfig.ou_theta / ou_dt must be positive");
    return c;
  }
  static DrqV2Config learner_config(const ResidualPolicyConfig& c) {
    DrqV2Config l = c.learner;
    l.obs_dim = k_residual_obs_dim;
    l.action_dim = 12;
    l.action_mask.assign(12, 0.0);
    for (std::size_t i = 0; i < 12; ++i) l.action_mask[i] = c.exploration_mask[i] ? 1.0 : 0.0;
    return l;
  }

  ResidualPolicyConfig config_;
  DrqV2<Scalar> learner_;
  Vector12 mask_;
  ScheduledOuNoise<Scalar> ou_;
  Rng explore_rng_;
  nn::Matrix<Scalar> episode_obs_;     ///< observations 0..T of the current episode
  nn::Matrix<Scalar> episode_action_;  ///< normalised residuals (residual / limit) 0..T-1
  Eigen::Index episode_step_ = 0;
  std::int64_t nonfinite_ = 0;
  Vector12 residual_ = Vector12::Zero();
};

}  // namespace hudor::policy
