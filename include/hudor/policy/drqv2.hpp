#pragma once
// DrQ-v2 (Yarats et al. 2021), state-based: a deterministic tanh actor explored with
// truncated-normal noise, twin critics with target copies updated by Polyak averaging, the
// clipped double-Q target and n-step returns. Defaults are those of HuDOR's reference learner
// (hidden 64 x 2, lr 1e-4, batch 64, gamma 0.99, n-step 3, tau 0.01, std 0.1 clipped at 0.1,
// replay 150k, 5000 exploration steps, critic / actor / target updates every 1 / 4 / 4 steps).
//
// The learner owns every piece of state that affects its future (networks, optimiser moments,
// target networks, counters, RNG states, the replay buffer, observation statistics) and writes
// all of it to a checkpoint, so a resumed run continues bit for bit.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hudor/policy/checkpoint.hpp"
#include "hudor/policy/error.hpp"
#include "hudor/policy/network.hpp"
#include "hudor/policy/replay_buffer.hpp"
#include "hudor/policy/rng.hpp"
#include "hudor/policy/schedule.hpp"

namespace hudor::policy {

/// Every hyperparameter of DrqV2; validate() names the first bad field.
struct DrqV2Config {
  Eigen::Index obs_dim = 17;
  Eigen::Index action_dim = 12;
  std::vector<Eigen::Index> hidden = {64, 64};  ///< actor and critic hidden widths
  bool layer_norm = false;                      ///< LayerNorm after each hidden Linear
  double actor_lr = 1e-4;
  double critic_lr = 1e-4;
  Eigen::Index batch_size = 64;
  double gamma = 0.99;
  int nstep = 3;
  double tau = 0.01;  ///< target <- tau * critic + (1 - tau) * target
  std::string stddev_schedule = "0.1";  ///< "0.1" or "linear(1.0, 0.1, 500000)"
  double stddev_clip = 0.1;            ///< clip of the noise in the critic target and actor loss
  Eigen::Index replay_capacity = 150000;
  std::int64_t num_expl_steps = 5000;  ///< act() returns uniform random actions before this step
  std::int64_t num_seed_steps = 5000;  ///< no updates before this step
  int update_every_steps = 1;          ///< critic update period (steps)
  /// Updates at each due step, each on its own minibatch (the update-to-data ratio; DrQ-v2: 1).
  int updates_per_step = 1;
  int actor_update_every_steps = 4;
  int target_update_every_steps = 4;
  /// Weight of the actor's temporal smoothness term, lambda mean ||mu(s) - mu(s')||^2 over the
  /// minibatch (s' its n-step next observation, mu the actor's mean; CAPS, Mysore et al., ICRA
  /// 2021), added to the actor's loss -Q: where the action changes nothing the critic's gradient is
  /// noise and pushes a tanh actor to its limits, phase by phase (docs/results.md). 0: none (the
  /// reference's learner).
  double actor_smoothness = 0.0;
  /// Weight of the actor's residual-magnitude term, lambda mean ||mask * mu(s)||^2 over the
  /// minibatch, added to the actor's loss -Q (behaviour regularisation toward the zero residual, as
  /// TD3+BC's toward the data's action; Fujimoto and Gu, NeurIPS 2021): the actor leaves its base
  /// only where the critic's gradient outweighs it. 0: none (the reference's learner;
  /// docs/sim_tasks_gap.md deviation 22).
  double actor_residual_penalty = 0.0;
  /// The actor's output layer starts at zero (nn::Mlp::zero_output_layer), so the untrained policy's
  /// mean action is 0: a residual policy starts as its base (experiment::RunConfig's base
  /// correction, docs/sim_tasks_gap.md deviation 21). false: DrQ-v2's orthogonal initialisation.
  bool zero_initial_actor = false;
  /// Critic-only updates (each on its own minibatch, each followed by a target update) before the
  /// first actor update, when updates begin (num_seed_steps): the actor's first steps then follow
  /// a critic fitted to the exploring episodes, not one fitted alongside it. 0: none (DrQ-v2's and
  /// the reference's learner; docs/sim_tasks_gap.md deviation 22).
  std::int64_t critic_warmup_updates = 0;
  bool normalize_observations = true;  ///< z-score observations with running statistics
  std::int64_t obs_stats_steps = 5000;  ///< statistics accumulate over the first steps, then freeze (-1: never)
  std::vector<double> action_mask;     ///< 0/1 per action dimension; empty: all learned
  std::uint64_t seed = 1;

  void validate() const {
    const auto bad = [](const std::string& field, const std::string& value, const std::string& why) {
      return PolicyError("DrqV2Config." + field + " = " + value + ": " + why);
    };
    if (obs_dim <= 0) throw bad("obs_dim", std::to_string(obs_dim), "must be positive");
    if (action_dim <= 0) throw bad("action_dim", std::to_string(action_dim), "must be positive");
    if (hidden.empty()) throw bad("hidden", "{}", "needs at least one layer");
    for (const auto h : hidden)
      if (h <= 0) throw bad("hidden", std::to_string(h), "widths must be positive");
    if (!(actor_lr > 0)) throw bad("actor_lr", std::to_string(actor_lr), "must be positive");
    if (!(critic_lr > 0)) throw bad("critic_lr", std::to_string(critic_lr), "must be positive");
    if (batch_size <= 0) throw bad("batch_size", std::to_string(batch_size), "must be positive");
    if (!(gamma >= 0 && gamma <= 1)) throw bad("gamma", std::to_string(gamma), "must lie in [0, 1]");
    if (nstep < 1) throw bad("nstep", std::to_string(nstep), "must be at least 1");
    if (!(tau > 0 && tau <= 1)) throw bad("tau", std::to_string(tau), "must lie in (0, 1]");
    StdSchedule::parse(stddev_schedule);
    if (!(stddev_clip >= 0)) throw bad("stddev_clip", std::to_string(stddev_clip), "must be non-negative");
    if (!(actor_smoothness >= 0) || !std::isfinite(actor_smoothness))
      throw bad("actor_smoothness", std::to_string(actor_smoothness), "must be finite and non-negative");
    if (replay_capacity < nstep) throw bad("replay_capacity", std::to_string(replay_capacity), "must hold at least nstep transitions");
    if (num_expl_steps < 0) throw bad("num_expl_steps", std::to_string(num_expl_steps), "must be non-negative");
    if (num_seed_steps < 0) throw bad("num_seed_steps", std::to_string(num_seed_steps), "must be non-negative");
    if (!(actor_residual_penalty >= 0) || !std::isfinite(actor_residual_penalty))
      throw bad("actor_residual_penalty", std::to_string(actor_residual_penalty), "must be finite and non-negative");
    if (critic_warmup_updates < 0) throw bad("critic_warmup_updates", std::to_string(critic_warmup_updates), "must be non-negative");
    if (update_every_steps < 1) throw bad("update_every_steps", std::to_string(update_every_steps), "must be at least 1");
    if (updates_per_step < 1) throw bad("updates_per_step", std::to_string(updates_per_step), "must be at least 1");
    if (actor_update_every_steps < 1)
      throw bad("actor_update_every_steps", std::to_string(actor_update_every_steps), "must be at least 1");
    if (target_update_every_steps < 1)
      throw bad("target_update_every_steps", std::to_string(target_update_every_steps), "must be at least 1");
    if (!action_mask.empty()) {
      if (static_cast<Eigen::Index>(action_mask.size()) != action_dim)
        throw bad("action_mask", std::to_string(action_mask.size()) + " entries", "needs action_dim entries");
      for (const double m : action_mask)
        if (m != 0.0 && m != 1.0) throw bad("action_mask", std::to_string(m), "entries must be 0 or 1");
    }
  }
};

/// The actor's temporal smoothness term (DrqV2Config::actor_smoothness) over a minibatch of B
/// action pairs: returns lambda / B sum_j ||mask * (mu_j - mu'_j)||^2, adds its gradient with
/// respect to mu to d_mu and writes the one with respect to mu' to d_mu_next (both action x B).
template <class Mu, class MuNext, class Mask, class DMu, class DMuNext>
double temporal_smoothness(const Mu& mu, const MuNext& mu_next, const Mask& mask, double lambda, DMu&& d_mu, DMuNext&& d_mu_next) {
  using Scalar = typename Mu::Scalar;
  const auto b = static_cast<double>(mu.cols());
  d_mu_next = ((mu - mu_next).array().colwise() * mask.array()).matrix();
  const double loss = lambda * static_cast<double>(d_mu_next.squaredNorm()) / b;
  d_mu_next *= static_cast<Scalar>(2.0 * lambda / b);
  d_mu += d_mu_next;
  d_mu_next = -d_mu_next;
  return loss;
}

/// The actor's residual-magnitude term (DrqV2Config::actor_residual_penalty) over a minibatch of B
/// actions: returns lambda / B sum_j ||mask * mu_j||^2 and adds its gradient to d_mu (action x B).
template <class Mu, class Mask, class DMu>
double residual_magnitude(const Mu& mu, const Mask& mask, double lambda, DMu&& d_mu) {
  using Scalar = typename Mu::Scalar;
  const auto b = static_cast<double>(mu.cols());
  double loss = 0.0;
  for (Eigen::Index j = 0; j < mu.cols(); ++j)
    for (Eigen::Index i = 0; i < mu.rows(); ++i) {
      const double m = static_cast<double>(mask[i] * mu(i, j));
      loss += m * m;
      d_mu(i, j) += static_cast<Scalar>(2.0 * lambda / b * m);
    }
  return lambda * loss / b;
}

/// The DrQ-v2 learner. act() picks an action in [-1, 1]^action_dim; observe() stores a
/// transition and runs the updates that are due. Scalar is float in practice.
template <class Scalar = float>
class DrqV2 {
 public:
  using Matrix = nn::Matrix<Scalar>;
  using Vector = nn::Vector<Scalar>;

  explicit DrqV2(const DrqV2Config& config) : config_(config) {
    config_.validate();
    schedule_ = StdSchedule::parse(config_.stddev_schedule);
    const Eigen::Index o = config_.obs_dim;
    const Eigen::Index a = config_.action_dim;
    const Eigen::Index b = config_.batch_size;
    Rng init(stream_seed(0));
    // Twice the minibatch: the smoothness term runs the actor on s and s' together.
    actor_ = nn::Mlp<Scalar>({o, a, config_.hidden, config_.layer_norm, true}, 2 * b, init);
    if (config_.zero_initial_actor) actor_.zero_output_layer();
    critic1_ = nn::Mlp<Scalar>({o + a, 1, config_.hidden, config_.layer_norm, false}, b, init);
    critic2_ = nn::Mlp<Scalar>({o + a, 1, config_.hidden, config_.layer_norm, false}, b, init);
    target1_ = critic1_;
    target2_ = critic2_;
    actor_opt_ = nn::Adam<Scalar>(actor_.num_params(), config_.actor_lr);
    critic1_opt_ = nn::Adam<Scalar>(critic1_.num_params(), config_.critic_lr);
    critic2_opt_ = nn::Adam<Scalar>(critic2_.num_params(), config_.critic_lr);
    replay_ = ReplayBuffer<Scalar>(o, a, config_.replay_capacity, config_.nstep, config_.gamma);
    stats_ = RunningStats<Scalar>(o);
    batch_ = ReplayBatch<Scalar>(o, a, b);
    mask_ = Vector::Ones(a);
    for (std::size_t i = 0; i < config_.action_mask.size(); ++i) mask_[static_cast<Eigen::Index>(i)] = static_cast<Scalar>(config_.action_mask[i]);
    act_rng_.reseed(stream_seed(1));
    update_rng_.reseed(stream_seed(2));
    action_ = Vector::Zero(a);
    target_q_ = Matrix::Zero(1, b);
    dq1_ = Matrix::Zero(1, b);
    dq2_ = Matrix::Zero(1, b);
    daction_ = Matrix::Zero(a, 2 * b);
    normals_ = Eigen::Array<Scalar, Eigen::Dynamic, 1>::Zero(a * b + 1);
    uniforms_ = Eigen::Array<Scalar, Eigen::Dynamic, 1>::Zero(a * b + 1);
  }

  [[nodiscard]] const DrqV2Config& config() const { return config_; }
  /// Transitions observed so far (the global step).
  [[nodiscard]] std::int64_t step() const { return step_; }
  [[nodiscard]] std::int64_t critic_updates() const { return critic_updates_; }
  [[nodiscard]] std::int64_t actor_updates() const { return actor_updates_; }
  [[nodiscard]] double stddev() const { return schedule_(step_); }
  [[nodiscard]] double last_critic_loss() const { return critic_loss_; }
  [[nodiscard]] double last_actor_loss() const { return actor_loss_; }
  /// The smoothness term of the last actor update (0 without it), part of last_actor_loss().
  [[nodiscard]] double last_smoothness_loss() const { return smoothness_loss_; }
  [[nodiscard]] double last_residual_loss() const { return residual_loss_; }

  /// The action for a raw observation, in [-1, 1]^action_dim (masked entries 0). eval: the
  /// actor's mean. Otherwise uniform random before num_expl_steps, then mean + std(step) N(0, 1)
  /// clamped to (-1, 1) (as DrQ-v2, unclipped at act time). Allocation-free; the reference is
  /// valid until the next call.
  template <class Derived>
  const Vector& act(const Eigen::MatrixBase<Derived>& obs, bool eval) {
    if (!eval && step_ < config_.num_expl_steps) {
      for (Eigen::Index i = 0; i < action_.size(); ++i)
        action_[i] = static_cast<Scalar>(act_rng_.uniform(-1.0, 1.0)) * mask_[i];
      return action_;
    }
    policy_mean(obs);
    if (!eval) {
      const auto std = static_cast<Scalar>(schedule_(step_));
      for (Eigen::Index i = 0; i < action_.size(); ++i)
        action_[i] = clamp_action(action_[i] + std * static_cast<Scalar>(act_rng_.normal()));
    }
    action_.array() *= mask_.array();
    return action_;
  }

  /// Makes this learner act as `learner` would at global step `step`: its actor's weights, the
  /// observation statistics and the step are copied (not the critics, the optimisers, the replay
  /// buffer or the random streams), and act()'s random stream restarts from act_seed. For an actor
  /// of parallel environments (experiment/training.hpp), a learner of the same configuration whose
  /// observe() is never called.
  void act_as(const DrqV2& learner, std::int64_t step, std::uint64_t act_seed) {
    if (learner.config_.obs_dim != config_.obs_dim || learner.config_.action_dim != config_.action_dim ||
        learner.actor_.num_params() != actor_.num_params())
      throw PolicyError("DrqV2::act_as: the learner's networks have another shape than this actor's");
    actor_.params() = learner.actor_.params();
    stats_ = learner.stats_;
    step_ = step;
    act_rng_.reseed(act_seed);
  }

  /// The actor's deterministic output tanh(pi(normalised obs)) into action_ (unmasked).
  template <class Derived>
  const Vector& policy_mean(const Eigen::MatrixBase<Derived>& obs) {
    auto in = actor_.input(1);
    if (config_.normalize_observations)
      stats_.normalize(obs, in);
    else
      in = obs;
    actor_.forward(1);
    action_ = actor_.output(1);
    return action_;
  }

  /// Stores a transition (raw observations, the action act() returned, the reward) and runs the
  /// updates that are due at the new step. episode_end: the episode stopped (time limit or
  /// terminal); terminal: no bootstrapping from next_obs.
  template <class O, class A, class N>
  void observe(const Eigen::MatrixBase<O>& obs, const Eigen::MatrixBase<A>& action, double reward,
               const Eigen::MatrixBase<N>& next_obs, bool terminal, bool episode_end) {
    if (config_.normalize_observations && (config_.obs_stats_steps < 0 || step_ < config_.obs_stats_steps))
      stats_.update(obs);
    replay_.add(obs, action, static_cast<Scalar>(reward), next_obs, terminal, episode_end);
    ++step_;
    if (step_ < config_.num_seed_steps || replay_.num_sampleable() == 0) return;
    if (critic_updates_ == 0) warm_up_critic();  // critic_updates_ is checkpointed: a resume does not repeat it
    const bool critic_due = step_ % config_.update_every_steps == 0;
    const bool actor_due = step_ % config_.actor_update_every_steps == 0;
    const bool target_due = step_ % config_.target_update_every_steps == 0;
    for (int k = 0; k < config_.updates_per_step; ++k) {
      if (critic_due || actor_due) sample_batch();
      if (critic_due) update_critic();
      if (actor_due) update_actor();
      if (target_due) update_targets();
    }
  }

  /// One full update on a fresh minibatch: critic, actor, targets (what the benchmark times).
  void update() {
    sample_batch();
    update_critic();
    update_actor();
    update_targets();
  }

  /// Draws the minibatch the next update_critic() / update_actor() use.
  void sample_batch() {
    replay_.sample(update_rng_, config_.batch_size, batch_, config_.normalize_observations ? &stats_ : nullptr);
  }

  /// Critic step on the current minibatch: L = mean (Q1 - y)^2 + mean (Q2 - y)^2,
  /// y = r + discount * min(Q1', Q2')(s', clip-noised pi(s')).
  void update_critic() {
    const Eigen::Index b = batch_.size;
    const Eigen::Index o = config_.obs_dim;
    const Eigen::Index a = config_.action_dim;
    twin_q_of_policy(batch_.next_obs.leftCols(b), target1_, target2_);
    target_q_.leftCols(b) = batch_.reward.leftCols(b) +
                            (batch_.discount.leftCols(b).array() *
                             target1_.output(b).array().min(target2_.output(b).array())).matrix();
    critic1_.input(b).topRows(o) = batch_.obs.leftCols(b);
    critic1_.input(b).bottomRows(a) = batch_.action.leftCols(b);
    critic2_.input(b) = critic1_.input(b);
    critic1_.forward(b);
    critic2_.forward(b);
    const auto scale = Scalar(2) / static_cast<Scalar>(b);
    dq1_.leftCols(b) = scale * (critic1_.output(b) - target_q_.leftCols(b));
    dq2_.leftCols(b) = scale * (critic2_.output(b) - target_q_.leftCols(b));
    critic_loss_ = static_cast<double>((critic1_.output(b) - target_q_.leftCols(b)).squaredNorm() +
                                       (critic2_.output(b) - target_q_.leftCols(b)).squaredNorm()) /
                   static_cast<double>(b);
    critic1_.backward(dq1_.leftCols(b), true, false);
    critic2_.backward(dq2_.leftCols(b), true, false);
    critic1_opt_.step(critic1_.params(), critic1_.grads());
    critic2_opt_.step(critic2_.params(), critic2_.grads());
    ++critic_updates_;
  }

  /// Actor step on the current minibatch: L = -mean min(Q1, Q2)(s, clip-noised pi(s)), the noise
  /// passing the gradient straight through (as DrQ-v2's TruncatedNormal), plus the smoothness term
  /// lambda mean ||mu(s) - mu(s')||^2 (DrqV2Config::actor_smoothness), its gradient through both,
  /// and the residual-magnitude term lambda mean ||mask mu(s)||^2 (DrqV2Config::actor_residual_penalty).
  void update_actor() {
    const Eigen::Index b = batch_.size;
    const Eigen::Index a = config_.action_dim;
    const bool smooth = config_.actor_smoothness > 0.0;
    const Eigen::Index n = smooth ? 2 * b : b;
    if (smooth) {
      actor_.input(n).leftCols(b) = batch_.obs.leftCols(b);
      actor_.input(n).rightCols(b) = batch_.next_obs.leftCols(b);
      actor_.forward(n);
      policy_q(batch_.obs.leftCols(b), critic1_, critic2_);
    } else {
      twin_q_of_policy(batch_.obs.leftCols(b), critic1_, critic2_);
    }
    const auto inv_b = Scalar(1) / static_cast<Scalar>(b);
    double loss = 0.0;
    for (Eigen::Index j = 0; j < b; ++j) {
      const Scalar q1 = critic1_.output(b)(0, j);
      const Scalar q2 = critic2_.output(b)(0, j);
      dq1_(0, j) = q1 <= q2 ? -inv_b : Scalar(0);
      dq2_(0, j) = q1 <= q2 ? Scalar(0) : -inv_b;
      loss -= static_cast<double>(std::min(q1, q2));
    }
    actor_loss_ = loss / static_cast<double>(b);
    critic1_.backward(dq1_.leftCols(b), false, true);
    critic2_.backward(dq2_.leftCols(b), false, true);
    daction_.leftCols(b) = ((critic1_.input_grad(b).bottomRows(a) + critic2_.input_grad(b).bottomRows(a)).array()
                                .colwise() * mask_.array()).matrix();
    smoothness_loss_ = 0.0;
    if (smooth) {
      smoothness_loss_ = temporal_smoothness(actor_.output(n).leftCols(b), actor_.output(n).rightCols(b), mask_, config_.actor_smoothness,
                                             daction_.leftCols(b), daction_.middleCols(b, b));
      actor_loss_ += smoothness_loss_;
    }
    residual_loss_ = 0.0;
    if (config_.actor_residual_penalty > 0.0) {
      residual_loss_ = residual_magnitude(actor_.output(n).leftCols(b), mask_, config_.actor_residual_penalty, daction_.leftCols(b));
      actor_loss_ += residual_loss_;
    }
    actor_.backward(daction_.leftCols(n), true, false);
    actor_opt_.step(actor_.params(), actor_.grads());
    ++actor_updates_;
  }

  /// DrqV2Config::critic_warmup_updates critic-only updates, each followed by a target update.
  void warm_up_critic() {
    for (std::int64_t k = 0; k < config_.critic_warmup_updates; ++k) {
      sample_batch();
      update_critic();
      update_targets();
    }
  }

  /// Polyak averaging of both target critics.
  void update_targets() {
    nn::soft_update(target1_.params(), critic1_.params(), config_.tau);
    nn::soft_update(target2_.params(), critic2_.params(), config_.tau);
  }

  [[nodiscard]] const nn::Mlp<Scalar>& actor() const { return actor_; }
  [[nodiscard]] const nn::Mlp<Scalar>& critic1() const { return critic1_; }
  [[nodiscard]] const nn::Mlp<Scalar>& critic2() const { return critic2_; }
  [[nodiscard]] const nn::Mlp<Scalar>& target_critic1() const { return target1_; }
  [[nodiscard]] const nn::Mlp<Scalar>& target_critic2() const { return target2_; }
  [[nodiscard]] const ReplayBuffer<Scalar>& replay() const { return replay_; }
  [[nodiscard]] const RunningStats<Scalar>& obs_stats() const { return stats_; }
  [[nodiscard]] const nn::Adam<Scalar>& actor_optimizer() const { return actor_opt_; }
  [[nodiscard]] const nn::Adam<Scalar>& critic1_optimizer() const { return critic1_opt_; }
  [[nodiscard]] const nn::Adam<Scalar>& critic2_optimizer() const { return critic2_opt_; }
  [[nodiscard]] const Rng& act_rng() const { return act_rng_; }
  [[nodiscard]] const Rng& update_rng() const { return update_rng_; }

  /// Appends the whole learner to a checkpoint under `name`.
  void save(CheckpointWriter& w, const std::string& name) const {
    w.text(name + ".kind", kind());
    w.value(name + ".obs_dim", static_cast<std::int64_t>(config_.obs_dim));
    w.value(name + ".action_dim", static_cast<std::int64_t>(config_.action_dim));
    w.value(name + ".num_hidden", static_cast<std::int64_t>(config_.hidden.size()));
    for (std::size_t i = 0; i < config_.hidden.size(); ++i)
      w.value(name + ".hidden" + std::to_string(i), static_cast<std::int64_t>(config_.hidden[i]));
    w.value(name + ".layer_norm", static_cast<std::int64_t>(config_.layer_norm));
    w.value(name + ".step", step_);
    w.value(name + ".critic_updates", critic_updates_);
    w.value(name + ".actor_updates", actor_updates_);
    const auto net = [&](const char* n, const nn::Mlp<Scalar>& m) { w.matrix(name + "." + n + ".params", m.params()); };
    const auto opt = [&](const char* n, const nn::Adam<Scalar>& o) { o.save(w, name + "." + n); };
    net("actor", actor_);
    net("critic1", critic1_);
    net("critic2", critic2_);
    net("target_critic1", target1_);
    net("target_critic2", target2_);
    opt("actor_adam", actor_opt_);
    opt("critic1_adam", critic1_opt_);
    opt("critic2_adam", critic2_opt_);
    w.rng(name + ".act_rng", act_rng_);
    w.rng(name + ".update_rng", update_rng_);
    stats_.save(w, name + ".obs_stats");
    replay_.save(w, name + ".replay");
  }

  /// What act_as() copies, for an actor in another process (experiment/mpi_training.hpp): the
  /// actor's weights and the observation statistics, under `name`.
  void save_acting(CheckpointWriter& w, const std::string& name) const {
    w.matrix(name + ".actor.params", actor_.params());
    stats_.save(w, name + ".obs_stats");
  }
  /// Reads what save_acting() wrote into this learner's actor weights and statistics (a learner of
  /// the same shape: the field's size is checked).
  void load_acting(CheckpointReader& r, const std::string& name) {
    r.matrix(name + ".actor.params", actor_.params(), actor_.num_params(), 1);
    stats_.load(r, name + ".obs_stats");
  }

  /// Reads what save() wrote into this learner. On a throw the learner may be partly loaded:
  /// load_checkpoint() loads into a copy and only commits on success.
  void load(CheckpointReader& r, const std::string& name) {
    const std::string k = r.text(name + ".kind");
    if (k != kind()) throw r.error(name + ".kind", "is '" + printable(k) + "', expected '" + kind() + "'");
    r.expect(name + ".obs_dim", static_cast<std::int64_t>(config_.obs_dim));
    r.expect(name + ".action_dim", static_cast<std::int64_t>(config_.action_dim));
    r.expect(name + ".num_hidden", static_cast<std::int64_t>(config_.hidden.size()));
    for (std::size_t i = 0; i < config_.hidden.size(); ++i)
      r.expect(name + ".hidden" + std::to_string(i), static_cast<std::int64_t>(config_.hidden[i]));
    r.expect(name + ".layer_norm", static_cast<std::int64_t>(config_.layer_norm));
    step_ = r.value<std::int64_t>(name + ".step");
    critic_updates_ = r.value<std::int64_t>(name + ".critic_updates");
    actor_updates_ = r.value<std::int64_t>(name + ".actor_updates");
    const auto net = [&](const char* n, nn::Mlp<Scalar>& m) {
      r.matrix(name + "." + n + ".params", m.params(), m.num_params(), 1);
    };
    const auto opt = [&](const char* n, nn::Adam<Scalar>& o) { o.load(r, name + "." + n); };
    net("actor", actor_);
    net("critic1", critic1_);
    net("critic2", critic2_);
    net("target_critic1", target1_);
    net("target_critic2", target2_);
    opt("actor_adam", actor_opt_);
    opt("critic1_adam", critic1_opt_);
    opt("critic2_adam", critic2_opt_);
    r.rng(name + ".act_rng", act_rng_);
    r.rng(name + ".update_rng", update_rng_);
    stats_.load(r, name + ".obs_stats");
    replay_.load(r, name + ".replay");
  }

  /// Writes the learner to `path` atomically.
  void save_checkpoint(const std::filesystem::path& path) const {
    CheckpointWriter w;
    save(w, "drqv2");
    w.write_file(path);
  }

  /// Replaces this learner's state by the checkpoint's; on any error (corrupt, truncated, wrong
  /// version or shape) throws PolicyError naming the file and field and leaves the learner as it was.
  void load_checkpoint(const std::filesystem::path& path) {
    CheckpointReader r(path);
    DrqV2 staged(*this);
    staged.load(r, "drqv2");
    r.finish();
    *this = std::move(staged);
  }

 private:
  static std::string kind() { return "hudor::policy::DrqV2<" + std::to_string(sizeof(Scalar) * 8) + "-bit>"; }

  [[nodiscard]] std::uint64_t stream_seed(std::uint64_t stream) const {
    return config_.seed * 0x9E3779B97F4A7C15ULL + stream * 0xD1B54A32D192ED03ULL;
  }

  static Scalar clamp_action(Scalar x) {
    constexpr auto edge = Scalar(1) - Scalar(1e-6);
    return std::clamp(x, -edge, edge);
  }

  /// Runs q1 and q2 on [obs, clip-noised pi(obs)] (the actor's activations stay for backward).
  template <class Obs>
  void twin_q_of_policy(const Obs& obs, nn::Mlp<Scalar>& q1, nn::Mlp<Scalar>& q2) {
    const Eigen::Index b = obs.cols();
    actor_.input(b) = obs;
    actor_.forward(b);
    policy_q(obs, q1, q2);
  }

  /// Runs q1 and q2 on [obs, clip-noised actor output] for the actor's last forward pass, whose
  /// first obs.cols() columns are obs.
  template <class Obs>
  void policy_q(const Obs& obs, nn::Mlp<Scalar>& q1, nn::Mlp<Scalar>& q2) {
    const Eigen::Index b = obs.cols();
    noisy_action(actor_.output(b), q1.input(b).bottomRows(config_.action_dim), update_rng_);
    q1.input(b).topRows(config_.obs_dim) = obs;
    q2.input(b) = q1.input(b);
    q1.forward(b);
    q2.forward(b);
  }

  /// out = mask * clamp(mu + clip(std * N(0, 1), -c, c), -1 + 1e-6, 1 - 1e-6).
  template <class Mu, class Out>
  void noisy_action(const Mu& mu, Out&& out, Rng& rng) {
    const auto std = static_cast<Scalar>(schedule_(step_));
    const auto clip = static_cast<Scalar>(config_.stddev_clip);
    draw_normals(rng, mu.size());
    Eigen::Index k = 0;
    for (Eigen::Index j = 0; j < mu.cols(); ++j)
      for (Eigen::Index i = 0; i < mu.rows(); ++i, ++k) {
        const Scalar eps = std::clamp(std * normals_[k], -clip, clip);
        out(i, j) = clamp_action(mu(i, j) + eps) * mask_[i];
      }
  }

  /// normals_[0, n) <- standard normals by Box-Muller on whole arrays, so that Eigen vectorises
  /// log, sqrt, sin and cos (one draw per coefficient was 15% of an update). Deterministic for a
  /// given build; the values differ from n calls of Rng::normal().
  void draw_normals(Rng& rng, Eigen::Index n) {
    const Eigen::Index m = (n + 1) / 2;
    auto u1 = uniforms_.head(m);
    auto u2 = uniforms_.segment(m, m);
    for (Eigen::Index i = 0; i < m; ++i) {
      u1[i] = Scalar(1) - static_cast<Scalar>(rng.next_u64() >> 40) * Scalar(0x1.0p-24);  // (0, 1]
      u2[i] = static_cast<Scalar>(rng.next_u64() >> 40) * Scalar(0x1.0p-24 * 2 * std::numbers::pi);
    }
    u1 = (Scalar(-2) * u1.log()).sqrt();
    normals_.head(m) = u1 * u2.cos();
    normals_.segment(m, m) = u1 * u2.sin();
  }

  DrqV2Config config_;
  StdSchedule schedule_;
  nn::Mlp<Scalar> actor_;
  nn::Mlp<Scalar> critic1_;
  nn::Mlp<Scalar> critic2_;
  nn::Mlp<Scalar> target1_;
  nn::Mlp<Scalar> target2_;
  nn::Adam<Scalar> actor_opt_;
  nn::Adam<Scalar> critic1_opt_;
  nn::Adam<Scalar> critic2_opt_;
  ReplayBuffer<Scalar> replay_;
  RunningStats<Scalar> stats_;
  ReplayBatch<Scalar> batch_;
  Vector mask_;
  Rng act_rng_;
  Rng update_rng_;
  std::int64_t step_ = 0;
  std::int64_t critic_updates_ = 0;
  std::int64_t actor_updates_ = 0;
  double critic_loss_ = 0.0;
  double actor_loss_ = 0.0;
  double smoothness_loss_ = 0.0;
  double residual_loss_ = 0.0;
  Vector action_;
  Matrix target_q_;
  Matrix dq1_;
  Matrix dq2_;
  Matrix daction_;
  Eigen::Array<Scalar, Eigen::Dynamic, 1> normals_;   ///< action noise of one minibatch
  Eigen::Array<Scalar, Eigen::Dynamic, 1> uniforms_;  ///< its Box-Muller inputs
};

}  // namespace hudor::policy
