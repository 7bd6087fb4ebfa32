#pragma once
// HuDOR's object-oriented reward: r_t = -scale * || W (T_R^t - T_H^t) ||, where T^t is the object
// motion of frame t (object_motion.hpp) of the robot's rollout (R) and of the human video (H), and
// W weights the axes. Dense over all frames or sparse on the last k frames (the music box uses 5);
// trajectories of unequal length are truncated to the shorter (as the reference code does) or the
// human trajectory is resampled to the robot's length.

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Core>

#include "hudor/reward/error.hpp"
#include "hudor/reward/object_motion.hpp"

namespace hudor::reward {

/// How trajectories of unequal length are compared.
enum class Alignment {
  truncate,  ///< both cut to the first min(T_R, T_H) frames (the reference code)
  resample,  ///< the human trajectory linearly resampled to the robot's T_R frames
};

/// Options of object_rewards.
struct RewardOptions {
  /// Compare [tx, ty, rot] instead of the translation [tx, ty] alone (the reference's default).
  bool rotation = false;
  /// 0: a reward on every frame; k > 0: only on the last k aligned frames, 0 before them.
  int last_frames = 0;
  Alignment alignment = Alignment::truncate;
  /// Multiplies every reward (see EpisodeRewardScaler for the reference's automatic scale).
  double scale = 1.0;
  /// Weights of tx, ty and rot inside the norm (the reference's bread task weights axes).
  Eigen::Vector3d axis_weights = Eigen::Vector3d::Ones();
};

/// The reference's axis importance (bread picking): the compared axes (tx, ty, and rot when
/// rotation) are ranked by the standard deviation of the human's motion over its frames and
/// weighted 0, 1, 2 in that order, so the axis along which the human's object moved least does
/// not count; an axis not compared gets 0. Ties keep the axis order.
template <class Derived>
[[nodiscard]] Eigen::Vector3d axis_importance_weights(const Eigen::MatrixBase<Derived>& human_motion, bool rotation) {
  const int axes = rotation ? 3 : 2;
  Eigen::Vector3d spread = Eigen::Vector3d::Zero();
  for (int a = 0; a < axes; ++a) {
    const auto row = human_motion.row(a).template cast<double>();
    const double mean = row.mean();
    spread[a] = std::sqrt((row.array() - mean).square().mean());
  }
  Eigen::Vector3d weights = Eigen::Vector3d::Zero();
  for (int a = 0; a < axes; ++a) {
    int rank = 0;
    for (int b = 0; b < axes; ++b) rank += spread[b] < spread[a] || (spread[b] == spread[a] && b < a);
    weights[a] = rank;
  }
  return weights;
}

/// Number of per-frame rewards for a human and a robot trajectory of these lengths.
[[nodiscard]] constexpr int reward_length(int human_frames, int robot_frames, Alignment alignment) {
  return alignment == Alignment::truncate ? std::min(human_frames, robot_frames) : robot_frames;
}

/// Per-frame rewards into rewards_out (sized reward_length(...) by the caller). Allocation-free and
/// noexcept; motions are 3 x T (object_motion) with T >= 1.
template <class DerivedH, class DerivedR, class DerivedOut>
void object_rewards(const Eigen::MatrixBase<DerivedH>& human_motion, const Eigen::MatrixBase<DerivedR>& robot_motion,
                    const RewardOptions& options, const Eigen::MatrixBase<DerivedOut>& rewards_out_) noexcept {
  using Scalar = typename DerivedOut::Scalar;
  auto& rewards_out = const_cast<Eigen::MatrixBase<DerivedOut>&>(rewards_out_);
  const auto human_frames = static_cast<int>(human_motion.cols());
  const auto robot_frames = static_cast<int>(robot_motion.cols());
  const int length = reward_length(human_frames, robot_frames, options.alignment);
  eigen_assert(rewards_out.size() == length && human_frames >= 1 && robot_frames >= 1);
  const int first = options.last_frames > 0 ? std::max(0, length - options.last_frames) : 0;
  const Eigen::Matrix<Scalar, 3, 1> w =
      options.axis_weights.template cast<Scalar>().cwiseProduct(
          Eigen::Matrix<Scalar, 3, 1>(1, 1, options.rotation ? Scalar(1) : Scalar(0)));
  const auto scale = static_cast<Scalar>(options.scale);
  // The human's time per robot frame when resampling (frame 0 to 0, last to last).
  const Scalar step = length > 1 ? Scalar(human_frames - 1) / Scalar(length - 1) : Scalar(0);
  for (int t = 0; t < first; ++t) rewards_out(t) = 0;
  for (int t = first; t < length; ++t) {
    Eigen::Matrix<Scalar, 3, 1> human;
    if (options.alignment == Alignment::truncate) {
      human = human_motion.col(t).template cast<Scalar>();
    } else {
      const Scalar s = step * Scalar(t);
      const int i = std::min(static_cast<int>(s), human_frames - 1);
      const int j = std::min(i + 1, human_frames - 1);
      const Scalar f = s - Scalar(i);
      human = ((Scalar(1) - f) * human_motion.col(i).template cast<Scalar>() +
               f * human_motion.col(j).template cast<Scalar>());
    }
    rewards_out(t) = -scale * w.cwiseProduct(robot_motion.col(t).template cast<Scalar>() - human).norm();
  }
}

/// Checks motions and options; throws RewardError naming the field and the value.
template <class DerivedH, class DerivedR>
void validate_reward_inputs(const Eigen::MatrixBase<DerivedH>& human_motion,
                            const Eigen::MatrixBase<DerivedR>& robot_motion, const RewardOptions& options) {
  const auto check = [](const auto& motion, const std::string& name) {
    if (motion.rows() != 3)
      throw RewardError(name + ": field 'rows': " + std::to_string(motion.rows()) + ", expected 3 (tx, ty, rot)");
    if (motion.cols() < 1) throw RewardError(name + ": field 'frames': 0, expected at least 1");
    if (!motion.allFinite()) throw RewardError(name + ": field 'motion': holds a non-finite value");
  };
  check(human_motion, "human motion");
  check(robot_motion, "robot motion");
  if (options.last_frames < 0)
    throw RewardError("reward options: field 'last_frames': " + std::to_string(options.last_frames) +
                      ", expected 0 (dense) or a positive count");
  if (!std::isfinite(options.scale))
    throw RewardError("reward options: field 'scale': " + std::to_string(options.scale) + " is not finite");
  if (!options.axis_weights.allFinite() || (options.axis_weights.array() < 0).any())
    throw RewardError("reward options: field 'axis_weights': must be finite and non-negative");
}

/// Per-frame rewards; throws RewardError (what names the comparison) on invalid motions or options,
/// on a truncation that would compare a single frame of a longer trajectory (always a reward of 0:
/// no motion to compare), and on a reward that is not finite (motions too large to compare).
template <class DerivedH, class DerivedR>
[[nodiscard]] Eigen::Matrix<typename DerivedR::Scalar, Eigen::Dynamic, 1> object_rewards(
    const Eigen::MatrixBase<DerivedH>& human_motion, const Eigen::MatrixBase<DerivedR>& robot_motion,
    const RewardOptions& options = {}, const std::string& what = "object rewards") {
  try {
    validate_reward_inputs(human_motion, robot_motion, options);
  } catch (const RewardError& e) {
    throw RewardError(what + ": " + e.what());
  }
  const int human_frames = static_cast<int>(human_motion.cols()), robot_frames = static_cast<int>(robot_motion.cols());
  const int length = reward_length(human_frames, robot_frames, options.alignment);
  if (options.alignment == Alignment::truncate && length < 2 && std::max(human_frames, robot_frames) > length)
    throw RewardError(what + ": truncate alignment would compare " + std::to_string(length) + " frame of the human's " +
                      std::to_string(human_frames) + " and the robot's " + std::to_string(robot_frames) +
                      ": a single frame has no motion and always scores 0 (use resample)");
  Eigen::Matrix<typename DerivedR::Scalar, Eigen::Dynamic, 1> rewards(length);
  object_rewards(human_motion, robot_motion, options, rewards);
  for (Eigen::Index t = 0; t < rewards.size(); ++t)
    if (!std::isfinite(rewards(t)))
      throw RewardError(what + ": the reward of frame " + std::to_string(t) + " is " + std::to_string(static_cast<double>(rewards(t))) +
                        " (not finite): the object motions are too large to compare (are the coordinates pixels?)");
  return rewards;
}

/// The sum of per-frame rewards; throws RewardError (naming what) when it is not finite.
template <class Derived>
[[nodiscard]] double checked_total(const Eigen::MatrixBase<Derived>& rewards, const std::string& what) {
  const double total = static_cast<double>(rewards.sum());
  if (!std::isfinite(total)) throw RewardError(what + ": the total reward " + std::to_string(total) + " is not finite");
  return total;
}

/// Preallocated buffers for episode_rewards: one per thread, sized for the longest episode.
template <class Scalar>
struct RewardWorkspace {
  ObjectMotion<Scalar> robot_motion;
  MotionWorkspace<Scalar> motion;
  explicit RewardWorkspace(int max_frames = 0, int max_points = 0) : robot_motion(3, max_frames), motion(max_points) {}
};

/// The reward of one robot episode against the (precomputed) human motion: the robot's object
/// motion from its tracks, then the per-frame rewards into rewards_out (sized reward_length(...)).
/// Allocation-free when the workspace holds at least T_R frames and N points; returns the motion status.
template <class Scalar, class DerivedH, class DerivedOut>
MotionResult episode_rewards(const Eigen::MatrixBase<DerivedH>& human_motion,
                             const tracking::PointTracks<Scalar>& robot_tracks, const MotionOptions& motion_options,
                             const RewardOptions& reward_options, RewardWorkspace<Scalar>& workspace,
                             const Eigen::MatrixBase<DerivedOut>& rewards_out) {
  if (workspace.robot_motion.cols() < robot_tracks.num_frames()) workspace.robot_motion.resize(3, robot_tracks.num_frames());
  auto robot_motion = workspace.robot_motion.leftCols(robot_tracks.num_frames());
  const auto result = object_motion(robot_tracks, motion_options, workspace.motion, robot_motion);
  if (result.ok()) object_rewards(human_motion, robot_motion, reward_options, rewards_out);
  return result;
}

/// The reference's automatic episode scale: after the first episode whose total reward is
/// non-zero, the scale is fixed so that that episode's total is target_total (-10), and every
/// episode's rewards are multiplied by it. Until then rewards pass unscaled (calibrated() is false).
class EpisodeRewardScaler {
 public:
  explicit EpisodeRewardScaler(double target_total = -10.0) : target_total_(target_total) {
    if (!(target_total < 0) || !std::isfinite(target_total))
      throw RewardError("EpisodeRewardScaler: field 'target_total': " + std::to_string(target_total) +
                        ", expected a finite negative total");
  }
  /// Scales one episode's rewards in place (fixing the scale on the first non-zero episode).
  template <class Derived>
  void apply(Eigen::MatrixBase<Derived>& rewards) {
    if (!calibrated_) {
      const double total = static_cast<double>(rewards.sum());
      if (total == 0.0) return;
      scale_ = std::abs(target_total_) / std::abs(total);
      calibrated_ = true;
    }
    rewards *= static_cast<typename Derived::Scalar>(scale_);
  }
  [[nodiscard]] bool calibrated() const { return calibrated_; }
  /// Restores a saved state (a resumed run scales like the run it continues); throws RewardError
  /// for a scale that is not finite and positive.
  void restore(bool calibrated, double scale) {
    if (!(scale > 0) || !std::isfinite(scale))
      throw RewardError("EpisodeRewardScaler: field 'scale': " + std::to_string(scale) + ", expected a finite positive scale");
    calibrated_ = calibrated;
    scale_ = calibrated ? scale : 1.0;
  }
  /// The fixed scale (1 until calibrated).
  [[nodiscard]] double scale() const { return scale_; }

 private:
  double target_total_;
  double scale_ = 1.0;
  bool calibrated_ = false;
};

}  // namespace hudor::reward
