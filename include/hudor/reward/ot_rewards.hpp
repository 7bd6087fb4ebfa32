#pragma once
// The paper's optimal-transport baselines.
//  - Image-OT (FISH / ROT): transport between the robot's and the human's sequences of per-frame
//    feature vectors (features.hpp) under the cosine cost, uniform marginals; frame i of the robot
//    gets r_i = -scale * sum_j P_ij C_ij. The reference: ot.sinkhorn(1/T, 1/T, C, reg = 0.01,
//    numItermax = 100).
//  - Point-OT: per frame, transport between the robot's and the human's visible object points
//    (normalised by the image size) under the squared Euclidean cost; r_t = -scale * <P_t, C_t>.

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hudor/reward/error.hpp"
#include "hudor/reward/object_motion.hpp"
#include "hudor/reward/object_rewards.hpp"
#include "hudor/reward/sinkhorn.hpp"
#include "hudor/tracking/point_tracks.hpp"

namespace hudor::reward {

/// -scale * sum_j P_ij C_ij for every row i: the transport cost each source element pays.
template <class DerivedP, class DerivedC, class DerivedOut>
void transport_rewards(const Eigen::MatrixBase<DerivedP>& plan, const Eigen::MatrixBase<DerivedC>& cost, double scale,
                       const Eigen::MatrixBase<DerivedOut>& rewards_out_) {
  auto& rewards_out = const_cast<Eigen::MatrixBase<DerivedOut>&>(rewards_out_);
  using Scalar = typename DerivedOut::Scalar;
  rewards_out = -static_cast<Scalar>(scale) * plan.cwiseProduct(cost).rowwise().sum().template cast<Scalar>();
}

/// Options of the Image-OT reward (defaults: the reference's).
struct ImageOtOptions {
  SinkhornOptions sinkhorn{};
  Cost cost = Cost::cosine;
  double scale = 1.0;
};

/// Buffers of image_ot_rewards, reused across episodes.
template <class Scalar>
struct ImageOtWorkspace {
  Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> cost, plan;
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> a, b;
  SinkhornWorkspace<Scalar> sinkhorn;
};

/// Image-OT rewards of the robot's T_R frames (rows of robot_features, T_R x d) against the human's
/// (T_H x d) into rewards_out (T_R). Inputs as check_cost_inputs wants.
template <class DerivedR, class DerivedH, class DerivedOut>
SinkhornResult image_ot_rewards(const Eigen::MatrixBase<DerivedR>& robot_features,
                                const Eigen::MatrixBase<DerivedH>& human_features, const ImageOtOptions& options,
                                ImageOtWorkspace<typename DerivedOut::Scalar>& w,
                                const Eigen::MatrixBase<DerivedOut>& rewards_out) {
  using Scalar = typename DerivedOut::Scalar;
  const Eigen::Index n = robot_features.rows(), m = human_features.rows();
  if (w.cost.rows() != n || w.cost.cols() != m) {
    w.cost.resize(n, m);
    w.plan.resize(n, m);
  }
  w.a.setConstant(n, Scalar(1) / Scalar(n));
  w.b.setConstant(m, Scalar(1) / Scalar(m));
  cost_matrix(robot_features, human_features, options.cost, w.cost);
  const auto result = sinkhorn(w.a, w.b, w.cost, options.sinkhorn, w.sinkhorn, w.plan);
  transport_rewards(w.plan, w.cost, options.scale, rewards_out);
  return result;
}

/// Image-OT rewards (checked inputs); throws RewardError naming the field.
template <class DerivedR, class DerivedH>
[[nodiscard]] Eigen::Matrix<typename DerivedR::Scalar, Eigen::Dynamic, 1> image_ot_rewards(
    const Eigen::MatrixBase<DerivedR>& robot_features, const Eigen::MatrixBase<DerivedH>& human_features,
    const ImageOtOptions& options = {}) {
  check_cost_inputs(robot_features, human_features, options.cost, "robot features", "human features");
  using Scalar = typename DerivedR::Scalar;
  const Eigen::Index n = robot_features.rows(), m = human_features.rows();
  check_sinkhorn_inputs(Eigen::VectorXd::Constant(n, 1.0 / static_cast<double>(n)),
                        Eigen::VectorXd::Constant(m, 1.0 / static_cast<double>(m)), Eigen::MatrixXd::Zero(n, m),
                        options.sinkhorn);
  ImageOtWorkspace<Scalar> workspace;
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> rewards(n);
  image_ot_rewards(robot_features, human_features, options, workspace, rewards);
  return rewards;
}

/// Options of the Point-OT reward.
struct PointOtOptions {
  SinkhornOptions sinkhorn{};
  /// Positions are divided by the image size before the cost (the rotation divisor is unused).
  ImageNormalisation normalisation{};
  /// At most this many visible points per set, taken evenly through the point order (Sinkhorn is
  /// quadratic in the points).
  int max_points = 256;
  /// The points a frame of either set is scored with (PointSelection: at least min_visible_points).
  PointSelection points{};
  /// Frames of unequal episodes: truncate, or take the human frame nearest in normalised time.
  Alignment alignment = Alignment::truncate;
  /// 0: a reward on every frame; k > 0: only on the last k aligned frames, 0 before them (as
  /// RewardOptions::last_frames: the paper scores the music box's last 5 frames for every method).
  int last_frames = 0;
  double scale = 1.0;
};

/// Buffers of point_ot_rewards (resized when the visible counts change).
template <class Scalar>
struct PointOtWorkspace {
  Eigen::Matrix<Scalar, Eigen::Dynamic, 2> robot_points, human_points;
  Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> cost, plan;
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> a, b;
  SinkhornWorkspace<Scalar> sinkhorn;
  std::vector<int> indices;
};

namespace internal {

// The visible points of frame t (every point with use_occluded_estimates), subsampled evenly to at most max_points, normalised; returns the count.
template <class Scalar>
int gather_points(const tracking::PointTracks<Scalar>& tracks, int t, const PointOtOptions& options,
                  std::vector<int>& indices, Eigen::Matrix<Scalar, Eigen::Dynamic, 2>& out) {
  indices.clear();
  for (int n = 0; n < tracks.num_points(); ++n)
    if (options.points.use_occluded_estimates || tracks.visible(t, n)) indices.push_back(n);
  const int visible = static_cast<int>(indices.size());
  const int k = std::min(visible, std::max(1, options.max_points));
  if (out.rows() != k) out.resize(k, 2);
  for (int i = 0; i < k; ++i) {
    const int n = indices[static_cast<std::size_t>(static_cast<long long>(i) * visible / k)];
    out(i, 0) = tracks.point(t, n).x() / static_cast<Scalar>(options.normalisation.width_px);
    out(i, 1) = tracks.point(t, n).y() / static_cast<Scalar>(options.normalisation.height_px);
  }
  return visible;
}

}  // namespace internal

/// Point-OT rewards of the robot's frames against the human's into rewards_out (sized
/// reward_length(T_H, T_R, options.alignment)). Returns the first reward frame at which the robot's
/// or the human's set has too few visible points (rewards from that frame on are unspecified).
template <class Scalar, class DerivedOut>
MotionResult point_ot_rewards(const tracking::PointTracks<Scalar>& human, const tracking::PointTracks<Scalar>& robot,
                              const PointOtOptions& options, PointOtWorkspace<Scalar>& w,
                              const Eigen::MatrixBase<DerivedOut>& rewards_out_) {
  auto& rewards_out = const_cast<Eigen::MatrixBase<DerivedOut>&>(rewards_out_);
  const int length = reward_length(human.num_frames(), robot.num_frames(), options.alignment);
  eigen_assert(rewards_out.size() == length);
  const int min_visible = std::max(1, options.points.min_visible_points);
  const int first = options.last_frames > 0 ? std::max(0, length - options.last_frames) : 0;
  for (int t = 0; t < first; ++t) rewards_out(t) = 0;
  for (int t = first; t < length; ++t) {
    int th = t;
    if (options.alignment == Alignment::resample)
      th = length > 1 ? static_cast<int>(std::lround(static_cast<double>(t) * (human.num_frames() - 1) / (length - 1))) : 0;
    const int nr = internal::gather_points(robot, t, options, w.indices, w.robot_points);
    if (nr < min_visible) return {MotionStatus::too_few_visible_points, t, nr};
    const int nh = internal::gather_points(human, th, options, w.indices, w.human_points);
    if (nh < min_visible) return {MotionStatus::too_few_visible_points, t, nh};
    const auto kr = w.robot_points.rows(), kh = w.human_points.rows();
    if (w.cost.rows() != kr || w.cost.cols() != kh) {
      w.cost.resize(kr, kh);
      w.plan.resize(kr, kh);
    }
    w.a.setConstant(kr, Scalar(1) / static_cast<Scalar>(kr));
    w.b.setConstant(kh, Scalar(1) / static_cast<Scalar>(kh));
    cost_matrix(w.robot_points, w.human_points, Cost::squared_euclidean, w.cost);
    sinkhorn(w.a, w.b, w.cost, options.sinkhorn, w.sinkhorn, w.plan);
    rewards_out(t) = -static_cast<typename DerivedOut::Scalar>(options.scale) *
                     static_cast<typename DerivedOut::Scalar>(w.plan.cwiseProduct(w.cost).sum());
  }
  return {};
}

/// Point-OT rewards (checked inputs); throws RewardError naming the tracks, the frame and the count.
template <class Scalar>
[[nodiscard]] Eigen::Matrix<Scalar, Eigen::Dynamic, 1> point_ot_rewards(const tracking::PointTracks<Scalar>& human,
                                                                        const tracking::PointTracks<Scalar>& robot,
                                                                        const PointOtOptions& options = {}) {
  for (const auto* tracks : {&human, &robot}) {
    const std::string name = tracks == &human ? "human" : "robot";
    if (tracks->num_frames() < 1 || tracks->num_points() < 1)
      throw RewardError(name + ": field 'shape': empty tracks (" + std::to_string(tracks->num_frames()) +
                        " frames, " + std::to_string(tracks->num_points()) + " points)");
    if (!tracks->positions.allFinite()) throw RewardError(name + ": field 'positions': holds a non-finite value");
  }
  if (!(options.normalisation.width_px > 0) || !(options.normalisation.height_px > 0))
    throw RewardError("point-OT options: field 'normalisation': the image size must be positive");
  if (options.last_frames < 0)
    throw RewardError("point-OT options: field 'last_frames': " + std::to_string(options.last_frames) +
                      ", expected 0 (dense) or a positive count");
  check_sinkhorn_inputs(Eigen::VectorXd::Ones(1), Eigen::VectorXd::Ones(1), Eigen::MatrixXd::Zero(1, 1),
                        options.sinkhorn);
  PointOtWorkspace<Scalar> workspace;
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> rewards(
      reward_length(human.num_frames(), robot.num_frames(), options.alignment));
  const auto result = point_ot_rewards(human, robot, options, workspace, rewards);
  if (!result.ok())
    throw RewardError("point-OT: field 'visible': reward frame " + std::to_string(result.frame) + " has " +
                      std::to_string(result.visible_points) + " visible points in one of the sets, fewer than " +
                      std::to_string(options.points.min_visible_points));
  return rewards;
}

}  // namespace hudor::reward
