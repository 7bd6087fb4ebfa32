#pragma once
// Exploration for the residual policy: Ornstein-Uhlenbeck noise, HuDOR's scheduled variant that
// re-anchors the process to the policy's action, and exploration masks over a robot's fingertip
// axes (3 per tip).

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "hudor/policy/checkpoint.hpp"
#include "hudor/policy/rng.hpp"

namespace hudor::policy {

/// The residual's axes for a robot with Tips fingertips: [tip 0, .., tip Tips-1] x [x, y, z], in
/// the robot model's tip order (the JACO + Allegro's: index, middle, ring, thumb).
template <int Tips>
inline constexpr int fingertip_axes = 3 * Tips;
/// Which fingertip axes the residual explores (true) and acts on.
template <int Tips>
using ExplorationMask = std::array<bool, static_cast<std::size_t>(3 * Tips)>;

/// Axis index of fingertip `tip` along `axis` (0 x, 1 y, 2 z).
constexpr int fingertip_axis(int tip, int axis) { return 3 * tip + axis; }

/// The mask as a 0/1 vector, to multiply residuals with.
template <class Scalar, std::size_t Axes>
Eigen::Matrix<Scalar, static_cast<int>(Axes), 1> mask_vector(const std::array<bool, Axes>& mask) {
  Eigen::Matrix<Scalar, static_cast<int>(Axes), 1> v;
  for (std::size_t i = 0; i < Axes; ++i) v[static_cast<Eigen::Index>(i)] = mask[i] ? Scalar(1) : Scalar(0);
  return v;
}

/// Ornstein-Uhlenbeck process, Euler-Maruyama: x <- x + theta (mu - x) dt + sigma sqrt(dt) N(0, 1).
/// Its stationary variance is sigma^2 / (2 theta) (exactly sigma^2 / (2 theta - theta^2 dt) for the
/// discrete recursion). Defaults are the reference's: theta 0.15, dt 0.01, mu 0.
/// Dim: the number of axes (fixed at compile time).
template <class Scalar, int Dim>
class OuNoise {
 public:
  using VectorType = Eigen::Matrix<Scalar, Dim, 1>;

  OuNoise() : OuNoise(Scalar(0.1)) {}
  explicit OuNoise(Scalar sigma, Scalar theta = Scalar(0.15), Scalar dt = Scalar(0.01))
      : sigma_(sigma), theta_(theta), dt_(dt), mu_(VectorType::Zero()), x_(VectorType::Zero()) {}

  /// Back to x0 = mu (the reference resets at every episode start).
  void reset() { x_ = mu_; }
  /// x0 drawn from the process's stationary distribution, N(mu, sigma^2 / (2 theta - theta^2 dt))
  /// per axis (exact for the discrete recursion): a start that holds an offset of the process's
  /// own size through an episode, which a start at mu reaches only after ~1 / (theta dt) steps.
  void reset_stationary(Rng& rng) {
    const Scalar std = stationary_std();
    for (Eigen::Index i = 0; i < x_.size(); ++i) x_[i] = mu_[i] + std * static_cast<Scalar>(rng.normal());
  }
  /// The stationary standard deviation of one axis.
  [[nodiscard]] Scalar stationary_std() const { return sigma_ / std::sqrt(Scalar(2) * theta_ - theta_ * theta_ * dt_); }
  /// Sets the previous value, so the next step starts from x.
  template <class Derived>
  void set_previous(const Eigen::MatrixBase<Derived>& x) {
    x_ = x;
  }
  /// One step of the process; returns the new value.
  const VectorType& step(Rng& rng) {
    const Scalar diffusion = sigma_ * std::sqrt(dt_);
    for (Eigen::Index i = 0; i < x_.size(); ++i)
      x_[i] += theta_ * (mu_[i] - x_[i]) * dt_ + diffusion * static_cast<Scalar>(rng.normal());
    return x_;
  }

  [[nodiscard]] const VectorType& value() const { return x_; }
  [[nodiscard]] Scalar sigma() const { return sigma_; }
  [[nodiscard]] Scalar theta() const { return theta_; }
  [[nodiscard]] Scalar dt() const { return dt_; }

  void save(CheckpointWriter& w, const std::string& name) const { w.matrix(name + ".x", x_); }
  void load(CheckpointReader& r, const std::string& name) {
    VectorType x;
    r.matrix(name + ".x", x, x_.size(), 1);
    x_ = x;
  }

 private:
  Scalar sigma_;
  Scalar theta_;
  Scalar dt_;
  VectorType mu_;
  VectorType x_;
};

/// HuDOR's ScheduledOUNoise, in residual metres (sigma = residual_limit):
///  - global step < num_expl_steps: the residual is the OU value halved (the reference scales the
///    process from [-2L, 2L] to [-L, L]);
///  - afterwards, every k-th episode step, the process is re-anchored to the policy's residual and
///    stepped once, k = int((step - E) / E) + 2 (E = num_expl_steps, or 1000 if E < 1000); other
///    steps use the policy's residual unchanged.
/// The reference code also resets an undefined `arm_ou_noise`; this implements the intent (one
/// process over the fingertip axes).
/// Where an episode's process starts (OuStart): at 0, as the reference does, or drawn from the
/// process's stationary distribution (our default for training, docs/results.md): the reference's
/// episodes run up to 120 steps, ours 15-30, in which a process started at 0 spreads only about
/// 0.05 L sqrt(t), under a millimetre at the contact steps of most tasks.
enum class OuStart { zero, stationary };

template <class Scalar, int Dim>
class ScheduledOuNoise {
 public:
  using VectorType = Eigen::Matrix<Scalar, Dim, 1>;

  ScheduledOuNoise() = default;
  ScheduledOuNoise(double residual_limit_m, std::int64_t num_expl_steps, double theta = 0.15, double dt = 0.01,
                   OuStart start = OuStart::zero)
      : num_expl_steps_(num_expl_steps), start_(start), noise_(static_cast<Scalar>(residual_limit_m), static_cast<Scalar>(theta),
                                                               static_cast<Scalar>(dt)) {}

  /// The re-anchoring period k at a global step past exploration.
  [[nodiscard]] std::int64_t period(std::int64_t global_step) const {
    const std::int64_t denom = num_expl_steps_ < 1000 ? 1000 : num_expl_steps_;
    return (global_step - num_expl_steps_) / denom + 2;
  }

  /// The explored residual (metres) given the policy's residual (metres). Call at every step;
  /// episode_step 0 restarts the process (OuStart).
  template <class Derived>
  VectorType explore(const Eigen::MatrixBase<Derived>& policy_residual, std::int64_t global_step,
                     std::int64_t episode_step, Rng& rng) {
    if (episode_step == 0) {
      if (start_ == OuStart::stationary) noise_.reset_stationary(rng);
      else noise_.reset();
    }
    if (global_step < num_expl_steps_) return noise_.step(rng) * Scalar(0.5);
    if (episode_step % period(global_step) == 0) {
      noise_.set_previous(policy_residual);
      return noise_.step(rng);
    }
    return policy_residual;
  }

  /// Whether global_step is in the exploring episodes (the residual is the OU value alone).
  [[nodiscard]] bool exploring(std::int64_t global_step) const { return global_step < num_expl_steps_; }
  [[nodiscard]] const OuNoise<Scalar, Dim>& process() const { return noise_; }
  void save(CheckpointWriter& w, const std::string& name) const { noise_.save(w, name); }
  void load(CheckpointReader& r, const std::string& name) { noise_.load(r, name); }

 private:
  std::int64_t num_expl_steps_ = 5000;
  OuStart start_ = OuStart::zero;
  OuNoise<Scalar, Dim> noise_;
};

}  // namespace hudor::policy
