#pragma once
// HuDOR's residual policy: the robot replays the fingertip trajectory retargeted from the human
// video (a_r) and a DrQ-v2 actor learns a bounded correction on the axes the task's exploration
// mask selects:  a = a_r + mask * residual_limit * pi(obs),  |a - a_r| <= residual_limit always.
//
// Sized by the robot's fingertips: Tips tips give A = 3 Tips residual axes ([tip 0 .. tip Tips-1]
// x xyz, the model's tip order; the JACO + Allegro: index, middle, ring, thumb, A = 12).
// Observation layout (residual_obs_dim<Tips> = 2 A + 5 values, 29 for four tips, in this order;
// the paper's four inputs, Sec. III-C: the retargeted fingertip targets a_r^t, the change of the
// measured fingertips s^t - s^(t-1), the tracked points' centroid and the object's motion):
//   [ 0,  A)    the replay's fingertip targets of this step, a_r,t plus the detected object offset,
//               metres, robot base frame (what the robot is told before the residual)
//   [ A, 2A)    the change of the robot's measured fingertips over the last step, s^t - s^(t-1) (FK
//               of the measured joints, metres, robot base frame; 0 at the episode's first step)
//   [2A, 2A+2)  object centroid, normalised image coordinates (x / width, y / height)
//   [2A+2, 2A+5) object motion: centroid translation x, y (normalised) and rotation term since the episode start
// The learner z-scores it with running statistics (DrqV2Config::normalize_observations).
//
// Rewards arrive at the end of an episode (HuDOR compares the whole object trajectory with the
// human's), so act() records the episode and end_episode(rewards) hands it to the learner.

#include <algorithm>
#include <array>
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

/// The observation's size for a robot with Tips fingertips (see the layout above).
template <int Tips>
inline constexpr int residual_obs_dim = 2 * fingertip_axes<Tips> + 5;

/// The inputs of one residual-policy step (see the layout above).
template <class Scalar, int Tips>
struct ResidualObservation {
  static constexpr int axes = fingertip_axes<Tips>;
  using Tipwise = Eigen::Matrix<Scalar, axes, 1>;
  Tipwise targets = Tipwise::Zero();                                                   ///< a_r,t (+ offset), m
  Tipwise fingertip_change = Tipwise::Zero();                                          ///< s^t - s^(t-1), measured, m
  Eigen::Matrix<Scalar, 2, 1> object_centroid = Eigen::Matrix<Scalar, 2, 1>::Zero();  ///< normalised px
  Eigen::Matrix<Scalar, 3, 1> object_motion = Eigen::Matrix<Scalar, 3, 1>::Zero();    ///< trans x, y; rot

  /// The observation vector (residual_obs_dim<Tips> values).
  [[nodiscard]] Eigen::Matrix<Scalar, residual_obs_dim<Tips>, 1> vector() const {
    Eigen::Matrix<Scalar, residual_obs_dim<Tips>, 1> v;
    v << targets, fingertip_change, object_centroid, object_motion;
    return v;
  }
};

/// How the residual explores during training.
enum class ResidualExploration {
  scheduled_ou,     ///< HuDOR's default: OU / 2 while exploring, then re-anchored OU every k steps
  truncated_normal  ///< plain DrQ-v2: uniform while exploring, then the schedule's Gaussian noise
};

template <int Tips>
struct ResidualPolicyConfig {
  /// The learner; obs_dim, action_dim and action_mask are set from this struct.
  DrqV2Config learner;
  /// The axes the residual acts on (default: every axis; a task's comes from its file,
  /// experiment::policy_config).
  ExplorationMask<Tips> exploration_mask = [] {
    ExplorationMask<Tips> all{};
    all.fill(true);
    return all;
  }();
  double residual_limit_m = 0.01;  ///< per-axis bound of |a - a_r|, metres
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
  /// Control steps each policy decision is held for (DrQ-v2's action repeat; the reference's: 1).
  /// The residual is chosen at episode steps 0, k, 2k, .. and commanded unchanged in between; the
  /// learner sees one transition per decision, its reward the sum of the held steps' rewards, so
  /// that a return spans k times fewer decisions. The exploration's schedule counts decisions.
  int action_repeat = 1;
  /// One residual per axis (x, y, z) for every explored fingertip instead of one per fingertip axis
  /// (the reference's): the actor has 3 outputs, each commanded on that axis of every fingertip the
  /// mask explores it on. For an error common to the fingertips (a tracking depth bias).
  bool shared_axes = false;
  /// Exploring episodes (scheduled OU, before learning starts) play one OU process per axis (x, y,
  /// z), commanded on that axis of every fingertip the mask explores it on, instead of one process
  /// per fingertip axis (the reference's): each exploring episode shifts the explored fingertips
  /// together, as one of hudor-gap's constant corrections does. The actor keeps one output per
  /// fingertip axis, and after the exploring episodes the noise is the reference's again.
  bool shared_exploration = false;
};

/// The decisions of an episode of `steps` control steps with an action repeat (rounded up: the
/// last decision may be held for fewer steps).
[[nodiscard]] constexpr std::int64_t decisions_in(std::int64_t steps, int action_repeat) { return (steps + action_repeat - 1) / action_repeat; }

/// Tips: the robot's fingertips (RobotModel::num_tips); the residual has 3 Tips axes.
template <class Scalar, int Tips>
class ResidualPolicy {
 public:
  static constexpr int axes = fingertip_axes<Tips>;
  static constexpr int obs_dim = residual_obs_dim<Tips>;
  using Config = ResidualPolicyConfig<Tips>;
  using Observation = ResidualObservation<Scalar, Tips>;
  using Residual = Eigen::Matrix<Scalar, axes, 1>;

  explicit ResidualPolicy(const Config& config)
      : config_(validated(config)), learner_(learner_config(config_)), mask_(mask_vector<Scalar>(config_.exploration_mask)),
        ou_(config_.residual_limit_m, config_.learner.num_expl_steps, config_.ou_theta, config_.ou_dt, config_.ou_start),
        episode_obs_(nn::Matrix<Scalar>::Zero(obs_dim, config_.max_episode_steps + 1)),
        episode_action_(nn::Matrix<Scalar>::Zero(action_dim(config_), config_.max_episode_steps)) {
    explore_rng_.reseed(config_.learner.seed * 0x9E3779B97F4A7C15ULL + 3 * 0xD1B54A32D192ED03ULL);
  }

  [[nodiscard]] const Config& config() const { return config_; }
  [[nodiscard]] DrqV2<Scalar>& learner() { return learner_; }
  [[nodiscard]] const DrqV2<Scalar>& learner() const { return learner_; }
  /// Steps taken in the current episode.
  [[nodiscard]] Eigen::Index episode_step() const { return episode_step_; }
  /// Decisions taken in the current episode (steps / action_repeat, rounded up).
  [[nodiscard]] Eigen::Index episode_decisions() const { return decisions(episode_step_); }
  /// The global step: transitions learned from plus the decisions of the current episode.
  [[nodiscard]] std::int64_t global_step() const { return learner_.step() + episode_decisions(); }
  /// Residuals the actor returned as NaN or infinite and that were replaced by zero.
  [[nodiscard]] std::int64_t nonfinite_residuals() const { return nonfinite_; }

  /// Starts an episode: the OU process restarts and the episode record empties at the next act(),
  /// which decides anew. Call it before the first act() of every episode, in evaluation too (the
  /// action repeat counts the episode's steps).
  void begin_episode() {
    episode_step_ = 0;
    eval_step_ = 0;
  }

  /// The residual (3 Tips values, metres) for this step, mask * residual_limit * pi(obs), each within
  /// +-residual_limit_m: the caller commands a_r + residual. eval: the actor's mean, no
  /// exploration, nothing recorded. Throws PolicyError if the episode exceeds max_episode_steps.
  const Residual& act(const Observation& observation, bool eval = false) {
    const auto limit = static_cast<Scalar>(config_.residual_limit_m);
    const Eigen::Index repeat = config_.action_repeat;
    if (eval) {
      // Between decisions the held residual is commanded again.
      if (eval_step_++ % repeat != 0) return residual_;
      expand(learner_.policy_mean(observation.vector()), limit, residual_);
    } else {
      if (episode_step_ >= config_.max_episode_steps)
        throw PolicyError("ResidualPolicy: episode longer than ResidualPolicyConfig.max_episode_steps = " +
                          std::to_string(config_.max_episode_steps));
      if (episode_step_ % repeat != 0) {
        ++episode_step_;
        return residual_;
      }
      const auto obs = observation.vector();
      const Eigen::Index decision = episode_decisions();
      // The learner's counters lag by the unlearned decisions of this episode.
      expand(learner_.act(obs, false), limit, residual_);
      if (config_.exploration == ResidualExploration::scheduled_ou) {
        residual_ = ou_.explore(residual_, global_step(), decision, explore_rng_);
        // Shared axes: each axis's noise is its leading fingertip's (one OU process per axis).
        // Shared exploration: the same, while the exploring episodes last.
        if (config_.shared_axes || (config_.shared_exploration && ou_.exploring(global_step())))
          for (int i = 0; i < axes; ++i) residual_[i] = residual_[leader_[static_cast<std::size_t>(i % 3)]];
      }
      episode_obs_.col(decision) = obs;
    }
    for (int i = 0; i < axes; ++i) {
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
      auto action = episode_action_.col(episode_decisions());
      if (config_.shared_axes)
        for (int a = 0; a < 3; ++a) action[a] = residual_[leader_[static_cast<std::size_t>(a)]] / limit;
      else
        action = residual_ / limit;
      ++episode_step_;
    }
    return residual_;
  }

  /// The last residual (metres), a - a_r.
  [[nodiscard]] const Residual& residual() const { return residual_; }

  /// Hands the recorded episode to the learner with one reward per step (rewards.size() must
  /// equal episode_step()): one transition per decision, rewarded with the sum over the steps it
  /// was held; the learner runs its scheduled updates. final_observation follows the last action;
  /// terminal: do not bootstrap from it (HuDOR's episodes end on a time limit;
  /// ResidualPolicyConfig::terminal_episode_end makes every episode's end terminal).
  template <class Rewards>
  void end_episode(const Rewards& rewards, const Observation& final_observation, bool terminal = false) {
    terminal = terminal || config_.terminal_episode_end;
    const auto n = static_cast<Eigen::Index>(rewards.size());
    if (n != episode_step_)
      throw PolicyError("ResidualPolicy::end_episode: " + std::to_string(n) + " rewards for " +
                        std::to_string(episode_step_) + " steps");
    for (Eigen::Index t = 0; t < n; ++t)
      if (!std::isfinite(static_cast<double>(rewards[t])))
        throw PolicyError("ResidualPolicy::end_episode: reward[" + std::to_string(t) + "] is not finite");
    const Eigen::Index repeat = config_.action_repeat;
    const Eigen::Index count = episode_decisions();
    episode_obs_.col(count) = final_observation.vector();
    episode_step_ = 0;
    for (Eigen::Index d = 0; d < count; ++d) {
      double reward = 0;
      for (Eigen::Index t = d * repeat; t < std::min(n, (d + 1) * repeat); ++t) reward += static_cast<double>(rewards[t]);
      learner_.observe(episode_obs_.col(d), episode_action_.col(d), reward, episode_obs_.col(d + 1), terminal && d + 1 == count, d + 1 == count);
    }
  }

  /// Makes this policy (an actor of parallel environments: a policy of the same configuration,
  /// e.g. actor_config's, that never learns) play its next episode as `learner` would at global
  /// step `step`: the learner's actor weights and observation statistics (DrqV2::act_as), its
  /// exploration schedule at that step, and exploration streams restarted from stream_seed (the
  /// episode's own, so that parallel episodes do not share their noise). Throws PolicyError for a
  /// learner of another configuration or one in the middle of an episode.
  void act_as(const ResidualPolicy& learner, std::int64_t step, std::uint64_t stream_seed) {
    if (learner.config_.action_repeat != config_.action_repeat || learner.config_.shared_axes != config_.shared_axes ||
        learner.config_.shared_exploration != config_.shared_exploration || learner.config_.exploration_mask != config_.exploration_mask || learner.config_.residual_limit_m != config_.residual_limit_m)
      throw PolicyError("ResidualPolicy::act_as: the learner's configuration differs from this actor's");
    if (learner.episode_step_ != 0) throw PolicyError("ResidualPolicy::act_as: the learner is in the middle of an episode");
    SplitMix64 seeds(stream_seed);
    learner_.act_as(learner.learner_, step, seeds.next());
    explore_rng_.reseed(seeds.next());
    episode_step_ = 0;
    eval_step_ = 0;
    nonfinite_ = 0;
  }

  /// Takes the episode an actor recorded (act_as) as this policy's current one, for end_episode()
  /// to hand to the learner; the actor's non-finite residuals are added to this policy's count.
  /// Throws PolicyError if this policy is in the middle of an episode of its own.
  void adopt_episode(const ResidualPolicy& actor) {
    if (episode_step_ != 0) throw PolicyError("ResidualPolicy::adopt_episode: this policy is in the middle of an episode");
    if (actor.config_.max_episode_steps != config_.max_episode_steps || actor.config_.action_repeat != config_.action_repeat ||
        actor.config_.shared_axes != config_.shared_axes)
      throw PolicyError("ResidualPolicy::adopt_episode: the actor's configuration differs from this policy's");
    const Eigen::Index count = actor.episode_decisions();
    episode_obs_.leftCols(count) = actor.episode_obs_.leftCols(count);
    episode_action_.leftCols(count) = actor.episode_action_.leftCols(count);
    episode_step_ = actor.episode_step_;
    nonfinite_ += actor.nonfinite_;
  }

  /// The configuration of an actor of a learner of configuration c (act_as): the same but for a
  /// replay buffer of the smallest size, since an actor stores no transitions.
  [[nodiscard]] static Config actor_config(Config c) {
    c.learner.replay_capacity = c.learner.nstep;
    return c;
  }

  /// What act_as() copies from a learner, for an actor in another process
  /// (experiment/mpi_training.hpp): the learner's actor weights and observation statistics.
  void save_acting(CheckpointWriter& w, const std::string& name) const { learner_.save_acting(w, name + ".learner"); }
  /// Reads what save_acting() wrote into this policy (then the learner act_as() copies from, in the
  /// actor's process); throws PolicyError in the middle of an episode or for another shape.
  void load_acting(CheckpointReader& r, const std::string& name) {
    if (episode_step_ != 0) throw PolicyError("ResidualPolicy::load_acting: the policy is in the middle of an episode");
    learner_.load_acting(r, name + ".learner");
  }

  /// The episode recorded so far (what adopt_episode() takes from an actor): its steps, its
  /// non-finite residuals, its decisions' observations and actions.
  void save_episode(CheckpointWriter& w, const std::string& name) const {
    w.value(name + ".episode_step", static_cast<std::int64_t>(episode_step_));
    w.value(name + ".nonfinite", nonfinite_);
    w.matrix(name + ".episode_obs", episode_obs_.leftCols(episode_decisions()));
    w.matrix(name + ".episode_action", episode_action_.leftCols(episode_decisions()));
  }
  /// Reads what save_episode() wrote as this policy's episode (an actor's, on the learner's side,
  /// for adopt_episode()); throws PolicyError naming the field for steps outside
  /// [0, max_episode_steps] or matrices of another shape.
  void load_episode(CheckpointReader& r, const std::string& name) {
    const auto steps = r.value<std::int64_t>(name + ".episode_step");
    if (steps < 0 || steps > config_.max_episode_steps)
      throw r.error(name + ".episode_step", "is " + std::to_string(steps) + ", outside [0, max_episode_steps]");
    nonfinite_ = r.value<std::int64_t>(name + ".nonfinite");
    const Eigen::Index count = decisions(steps);
    nn::Matrix<Scalar> m;
    r.matrix(name + ".episode_obs", m, obs_dim, count);
    episode_obs_.leftCols(count) = m;
    r.matrix(name + ".episode_action", m, action_dim(config_), count);
    episode_action_.leftCols(count) = m;
    episode_step_ = steps;
  }

  void save(CheckpointWriter& w, const std::string& name) const {
    learner_.save(w, name + ".learner");
    save_episode(w, name);
    ou_.save(w, name + ".ou");
    w.rng(name + ".explore_rng", explore_rng_);
  }
  void load(CheckpointReader& r, const std::string& name) {
    learner_.load(r, name + ".learner");
    load_episode(r, name);
    // The held residual is not stored: a checkpoint taken between two decisions could not resume.
    if (episode_step_ % config_.action_repeat != 0)
      throw r.error(name + ".episode_step", "is " + std::to_string(episode_step_) + ", between two decisions of action_repeat " +
                                                std::to_string(config_.action_repeat));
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
  static Config validated(const Config& c) {
    if (!(c.residual_limit_m > 0) || !std::isfinite(c.residual_limit_m))
      throw PolicyError("ResidualPolicyConfig.residual_limit_m = " + std::to_string(c.residual_limit_m) + ": must be positive");
    if (c.max_episode_steps <= 0)
      throw PolicyError("ResidualPolicyConfig.max_episode_steps = " + std::to_string(c.max_episode_steps) + ": must be positive");
    if (!(c.ou_theta > 0) || !(c.ou_dt > 0))
      throw PolicyError("ResidualPolicyConfig.ou_theta / ou_dt must be positive");
    if (c.action_repeat < 1)
      throw PolicyError("ResidualPolicyConfig.action_repeat = " + std::to_string(c.action_repeat) + ": must be at least 1");
    return c;
  }
  /// The learner's action size: one per fingertip axis, or 3 with shared axes.
  [[nodiscard]] static Eigen::Index action_dim(const Config& c) { return c.shared_axes ? 3 : axes; }
  /// The residual (metres) of the learner's action in [-1, 1] (before the mask).
  template <class Action>
  void expand(const Action& action, Scalar limit, Residual& out) const {
    for (int i = 0; i < axes; ++i) out[i] = limit * action[config_.shared_axes ? i % 3 : i];
  }
  /// Per axis, the first fingertip axis the mask explores it on (its own index without shared axes).
  static std::array<int, 3> leaders(const Config& c) {
    std::array<int, 3> l{0, 1, 2};
    for (int a = 0; a < 3; ++a)
      for (int i = axes - 3 + a; i >= 0; i -= 3)
        if (c.exploration_mask[static_cast<std::size_t>(i)]) l[static_cast<std::size_t>(a)] = i;
    return l;
  }
  /// Decisions in `steps` episode steps.
  [[nodiscard]] Eigen::Index decisions(Eigen::Index steps) const { return decisions_in(steps, config_.action_repeat); }
  static DrqV2Config learner_config(const Config& c) {
    DrqV2Config l = c.learner;
    l.obs_dim = obs_dim;
    l.action_dim = action_dim(c);
    l.action_mask.assign(static_cast<std::size_t>(l.action_dim), 0.0);
    for (std::size_t i = 0; i < static_cast<std::size_t>(axes); ++i)
      if (c.exploration_mask[i]) l.action_mask[c.shared_axes ? i % 3 : i] = 1.0;
    return l;
  }

  Config config_;
  std::array<int, 3> leader_ = leaders(config_);
  DrqV2<Scalar> learner_;
  Residual mask_;
  ScheduledOuNoise<Scalar, axes> ou_;
  Rng explore_rng_;
  nn::Matrix<Scalar> episode_obs_;     ///< observations 0..T of the current episode
  nn::Matrix<Scalar> episode_action_;  ///< normalised residuals (residual / limit) 0..T-1
  Eigen::Index episode_step_ = 0;
  Eigen::Index eval_step_ = 0;  ///< steps of the current evaluation episode (the action repeat)
  std::int64_t nonfinite_ = 0;
  Residual residual_ = Residual::Zero();
};

}  // namespace hudor::policy
