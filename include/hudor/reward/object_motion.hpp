#pragma once
// The object's motion per frame, as the paper defines it from point tracks: the translation of the
// centroid since frame 1 and a rotation term, the mean over points of the 2-D cross product
//   rot_t = (1/K) sum_n (p_t^n - c_t) x (p_1^n - c_1),   a x b = a_x b_y - a_y b_x,
// where only the K points visible in both frame t and frame 1 count, and c_t, c_1 are the centroids
// of those same points (so a point vanishing behind the hand does not move the centroid). For a
// rigid rotation about the centroid by theta, measured from +x towards +y (clockwise on screen, as
// y points down), rot_t = -sin(theta) * mean |p_1 - c_1|^2 (px^2): it is not an angle.

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hudor/reward/error.hpp"
#include "hudor/tracking/point_tracks.hpp"

namespace hudor::reward {

/// Per-frame object motion, one column per frame: translation x, translation y of the centroid
/// since frame 1 (px, or image fractions when normalised) and the rotation term (px^2, or
/// normalised as ImageNormalisation says).
template <class Scalar>
using ObjectMotion = Eigen::Matrix<Scalar, 3, Eigen::Dynamic>;
using ObjectMotionf = ObjectMotion<float>;
using ObjectMotiond = ObjectMotion<double>;

/// Normalisation by image size. The defaults are the reference code's: x / 640, y / 480 and the
/// rotation term / 2 pi (it uses 640 x 480 even for 480 x 480 crops: set your frame size).
/// The rotation term is computed on normalised coordinates (px^2 / (width * height)), then divided.
struct ImageNormalisation {
  double width_px = 640.0;
  double height_px = 480.0;
  double rotation_divisor = 2.0 * std::numbers::pi;
};

/// Which tracked points a frame's motion is computed from. One definition, one default, for every
/// user: the object motion, Point-OT, the pipeline's rewards (pipeline::RewardSettings) and the
/// policy's observation (pipeline::ObjectObserverOptions).
struct PointSelection {
  /// Fewest points scored in both frame t and frame 1 for frame t to have a motion (at least 1).
  int min_visible_points = 3;
  /// Score every point at its tracked position, visible or not: the visibility flags are ignored.
  /// On by default, as the reference does: it drops CoTracker's visibility and uses every
  /// predicted track, and a tracker that carries occluded points with the object's fitted motion
  /// (the rigid tracker) gives estimates worth scoring; without it a frame in which the hand hides
  /// the object has no motion. Off: only points visible in frame t and frame 1 count.
  bool use_occluded_estimates = true;
};

/// Options of object_motion.
struct MotionOptions {
  PointSelection points{};
  /// Off by default: translations in pixels, the rotation term in px^2.
  std::optional<ImageNormalisation> normalisation;
};

/// Why object_motion stopped.
enum class MotionStatus {
  ok,
  too_few_visible_points,  ///< frame `frame` (0-based) has fewer than min_visible_points points also visible in frame 0
};

/// The outcome of the allocation-free object_motion: the caller decides what a bad frame means.
struct MotionResult {
  MotionStatus status = MotionStatus::ok;
  int frame = -1;           ///< the first frame that failed, or -1
  int visible_points = 0;   ///< points visible in that frame and frame 1
  [[nodiscard]] bool ok() const { return status == MotionStatus::ok; }
};

/// Frame 0 of the tracks in the form the per-frame sums want, reused across frames and episodes:
/// a 3 x 2N row-major matrix whose rows, dotted with a frame's interleaved coordinates (x0, y0,
/// x1, y1, ...), give the sum of x, the sum of y and the sum of the cross products with frame 0
/// (relative to an origin near the object) over the points scored in frame 0 (columns of the
/// others are 0), frame 0's visibility and its sums. set_first_frame fills it; frame_motion
/// then gives any later frame's motion against it (online, one frame at a time).
template <class Scalar>
struct MotionWorkspace {
  Eigen::Matrix<Scalar, 3, Eigen::Dynamic, Eigen::RowMajor> weights;
  Eigen::Matrix<bool, Eigen::Dynamic, 1> first_visible;
  int points = 0;            ///< N of the prepared frame 0 (0: none prepared)
  bool every_point = false;  ///< MotionOptions::use_occluded_estimates of the prepared frame 0
  Scalar origin_x = 0, origin_y = 0;          ///< an origin near the object (a point of frame 0)
  Scalar count = 0, sum_bx = 0, sum_by = 0;  ///< frame 0's scored points and their sums about the origin
  Scalar scale_x = 1, scale_y = 1, scale_rotation = 1;  ///< MotionOptions::normalisation's factors
  MotionWorkspace() = default;
  explicit MotionWorkspace(int max_points) { reserve(max_points); }
  /// Sizes the buffers for max_points points (nothing allocates afterwards for N = max_points).
  void reserve(int max_points) {
    if (weights.cols() != 2 * static_cast<Eigen::Index>(max_points)) weights.resize(3, 2 * static_cast<Eigen::Index>(max_points));
    if (first_visible.size() != max_points) first_visible.resize(max_points);
  }
};

/// Prepares workspace with frame `frame` of tracks as the motion's frame 0 (the first frame, or
/// the frame an online record restarts from). Allocation-free once the workspace holds N points.
template <class Scalar>
void set_first_frame(const tracking::PointTracks<Scalar>& tracks, int frame, const MotionOptions& options,
                     MotionWorkspace<Scalar>& workspace) noexcept {
  const int points = tracks.num_points();
  workspace.reserve(points);
  workspace.points = points;
  workspace.every_point = options.points.use_occluded_estimates;
  const Scalar* positions = tracks.positions.data() + 2 * static_cast<Eigen::Index>(frame) * points;
  const bool* visible = tracks.visible.data() + static_cast<Eigen::Index>(frame) * points;
  // An origin near the object keeps the cross products free of cancellation.
  Scalar ox = 0, oy = 0;
  for (int n = 0; n < points; ++n) {
    if (workspace.every_point || visible[n]) {
      ox = positions[2 * n];
      oy = positions[2 * n + 1];
      break;
    }
  }
  auto& weights = workspace.weights;
  Scalar count = 0, sum_bx = 0, sum_by = 0;
  for (int n = 0; n < points; ++n) {
    const bool scored = workspace.every_point || visible[n];
    const Scalar v = scored ? Scalar(1) : Scalar(0);
    const Scalar bx = positions[2 * n] - ox, by = positions[2 * n + 1] - oy;
    workspace.first_visible[n] = scored;
    weights(0, 2 * n) = v;
    weights(0, 2 * n + 1) = 0;
    weights(1, 2 * n) = 0;
    weights(1, 2 * n + 1) = v;
    weights(2, 2 * n) = v * by;  // (x, y) x (bx, by) = x by - y bx
    weights(2, 2 * n + 1) = -v * bx;
    count += v;
    sum_bx += v * bx;
    sum_by += v * by;
  }
  workspace.origin_x = ox;
  workspace.origin_y = oy;
  workspace.scale_x = workspace.scale_y = workspace.scale_rotation = 1;
  if (options.normalisation) {
    workspace.scale_x = static_cast<Scalar>(1.0 / options.normalisation->width_px);
    workspace.scale_y = static_cast<Scalar>(1.0 / options.normalisation->height_px);
    workspace.scale_rotation = static_cast<Scalar>(
        1.0 / (options.normalisation->width_px * options.normalisation->height_px * options.normalisation->rotation_divisor));
  }
  workspace.count = count;
  workspace.sum_bx = sum_bx;
  workspace.sum_by = sum_by;
}

/// The motion of frame `frame` of tracks against the workspace's frame 0 (set_first_frame, same
/// N and options; the normalisation is the one set_first_frame saw) into motion_out (a 3-vector). Allocation-free and noexcept; the status says when too few
/// points are scored in both frames (motion_out is then unspecified).
template <class Scalar, class Derived>
MotionResult frame_motion(const tracking::PointTracks<Scalar>& tracks, int frame, const MotionOptions& options,
                          const MotionWorkspace<Scalar>& workspace, const Eigen::MatrixBase<Derived>& motion_out_) noexcept {
  auto& motion_out = const_cast<Eigen::MatrixBase<Derived>&>(motion_out_);
  const int points = workspace.points;
  eigen_assert(points == tracks.num_points() && motion_out.size() == 3);
  const auto& weights = workspace.weights;
  const Eigen::Map<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>> xy(tracks.positions.data() + 2 * static_cast<Eigen::Index>(frame) * points,
                                                                       2 * static_cast<Eigen::Index>(points));
  const Scalar ox = workspace.origin_x, oy = workspace.origin_y;
  // Sums over the points scored in frame 0 as three vectorised dot products, then the few points
  // scored in frame 0 but hidden in this frame taken out again.
  eigen_assert(weights.cols() == xy.size());
  Scalar ax = weights.row(0).dot(xy), ay = weights.row(1).dot(xy), cross = weights.row(2).dot(xy);
  Scalar count = workspace.count, bx = workspace.sum_bx, by = workspace.sum_by;
  if (!workspace.every_point) {
    const bool* first_visible = workspace.first_visible.data();
    const bool* visible = tracks.visible.data() + static_cast<Eigen::Index>(frame) * points;
    const auto take_out = [&](int n) {
      const Scalar x = xy(2 * n), y = xy(2 * n + 1);
      ax -= x;
      ay -= y;
      cross -= x * weights(2, 2 * n) + y * weights(2, 2 * n + 1);
      bx += weights(2, 2 * n + 1);  // frame 0's bx = -weights(2, 2n + 1)
      by -= weights(2, 2 * n);      // frame 0's by = weights(2, 2n)
      count -= 1;
    };
    // Eight visibility bytes at a time: most words have every point of frame 0 still visible.
    int n = 0;
    if constexpr (std::endian::native == std::endian::little) {
      constexpr std::uint64_t ones = 0x0101010101010101ull;
      for (; n + 8 <= points; n += 8) {
        std::uint64_t now, before;
        std::memcpy(&now, visible + n, 8);
        std::memcpy(&before, first_visible + n, 8);
        for (std::uint64_t hidden = before & ~now & ones; hidden != 0; hidden &= hidden - 1)
          take_out(n + std::countr_zero(hidden) / 8);
      }
    }
    for (; n < points; ++n)
      if (first_visible[n] && !visible[n]) take_out(n);
  }
  const int visible_points = static_cast<int>(count);
  if (visible_points < std::max(1, options.points.min_visible_points)) return {MotionStatus::too_few_visible_points, frame, visible_points};
  const Scalar sx = workspace.scale_x, sy = workspace.scale_y, srot = workspace.scale_rotation;
  const Scalar inv = Scalar(1) / count;
  // Centroids relative to the origin: c_t - o and c_0 - o.
  const Scalar cx = ax * inv - ox, cy = ay * inv - oy;
  bx *= inv;
  by *= inv;
  // sum (a - c_a) x (b - c_b) = sum (a - o) x b' - K (c_a - o) x c_b', with b' = b - o;
  // sum (a - o) x b' = sum a x b' - o x sum b'.
  const Scalar shifted_cross = cross - count * (ox * by - oy * bx);
  motion_out(0) = (cx - bx) * sx;
  motion_out(1) = (cy - by) * sy;
  motion_out(2) = (shifted_cross * inv - (cx * by - cy * bx)) * srot;
  return {MotionStatus::ok, -1, visible_points};
}

/// Object motion of every frame into motion_out (3 x T, sized by the caller). Allocation-free and
/// noexcept once the workspace holds N points; tracks must be valid (tracking::validate_tracks).
/// On failure returns the first frame with too few visible points; columns from that frame on are
/// unspecified.
template <class Scalar, class Derived>
MotionResult object_motion(const tracking::PointTracks<Scalar>& tracks, const MotionOptions& options,
                           MotionWorkspace<Scalar>& workspace, const Eigen::MatrixBase<Derived>& motion_out_) noexcept {
  auto& motion_out = const_cast<Eigen::MatrixBase<Derived>&>(motion_out_);
  const int frames = tracks.num_frames();
  eigen_assert(motion_out.rows() == 3 && motion_out.cols() == frames);
  set_first_frame(tracks, 0, options, workspace);
  for (int t = 0; t < frames; ++t) {
    const MotionResult result = frame_motion(tracks, t, options, workspace, motion_out.col(t));
    if (!result.ok()) return result;
  }
  return {};
}

/// As above with a workspace of its own (allocates; use the workspace overload in a loop).
template <class Scalar, class Derived>
MotionResult object_motion(const tracking::PointTracks<Scalar>& tracks, const MotionOptions& options,
                           const Eigen::MatrixBase<Derived>& motion_out) {
  MotionWorkspace<Scalar> workspace(tracks.num_points());
  return object_motion(tracks, options, workspace, motion_out);
}

namespace detail {

// Throws RewardError naming `what` and the field for invalid options or tracks.
template <class Scalar>
void check_motion_inputs(const tracking::PointTracks<Scalar>& tracks, const MotionOptions& options, const std::string& what) {
  if (options.points.min_visible_points < 1)
    throw RewardError(what + ": field 'min_visible_points': " + std::to_string(options.points.min_visible_points) +
                      ", expected at least 1");
  if (options.normalisation) {
    const auto& n = *options.normalisation;
    if (!(n.width_px > 0) || !(n.height_px > 0) || !(n.rotation_divisor > 0))
      throw RewardError(what + ": field 'normalisation': width " + std::to_string(n.width_px) + ", height " +
                        std::to_string(n.height_px) + ", rotation divisor " + std::to_string(n.rotation_divisor) +
                        " must all be positive");
  }
  if (tracks.num_frames() < 1 || tracks.num_points() < 1)
    throw RewardError(what + ": field 'shape': empty tracks (" + std::to_string(tracks.num_frames()) + " frames, " +
                      std::to_string(tracks.num_points()) + " points)");
  if (tracks.positions.cols() != static_cast<Eigen::Index>(tracks.num_frames()) * tracks.num_points())
    throw RewardError(what + ": field 'positions': " + std::to_string(tracks.positions.cols()) +
                      " columns, expected T*N = " + std::to_string(tracks.num_frames() * tracks.num_points()));
  if (!tracks.positions.allFinite())
    throw RewardError(what + ": field 'positions': holds a non-finite value (NaN or infinity)");
}

}  // namespace detail

/// Object motion of every frame; throws RewardError naming `what`, the frame and the count when a
/// frame has too few visible points, or when the options are invalid.
template <class Scalar>
[[nodiscard]] ObjectMotion<Scalar> object_motion(const tracking::PointTracks<Scalar>& tracks,
                                                 const MotionOptions& options = {},
                                                 const std::string& what = "tracks") {
  detail::check_motion_inputs(tracks, options, what);
  ObjectMotion<Scalar> motion(3, tracks.num_frames());
  const auto result = object_motion(tracks, options, motion);
  if (!result.ok())
    throw RewardError(what + ": field 'visible': frame " + std::to_string(result.frame) + " has " +
                      std::to_string(result.visible_points) + " points visible in it and in the first frame, fewer than " +
                      std::to_string(options.points.min_visible_points));
  return motion;
}

/// A frame whose object position is unknown: fewer than min_visible_points points are scored in
/// it and in frame 0 (the tracker lost the object, or marked the frame unknown: no point visible).
struct UnknownFrame {
  int frame = 0;
  int visible_points = 0;  ///< scored in it and in frame 0
};

/// Every unknown frame of tracks, in order (empty: the motion of every frame is known). Throws
/// RewardError naming `what` for invalid options or tracks.
template <class Scalar>
[[nodiscard]] std::vector<UnknownFrame> unknown_frames(const tracking::PointTracks<Scalar>& tracks, const MotionOptions& options = {},
                                                       const std::string& what = "tracks") {
  detail::check_motion_inputs(tracks, options, what);
  MotionWorkspace<Scalar> workspace(tracks.num_points());
  set_first_frame(tracks, 0, options, workspace);
  std::vector<UnknownFrame> out;
  Eigen::Matrix<Scalar, 3, 1> m;
  for (int t = 0; t < tracks.num_frames(); ++t) {
    const MotionResult r = frame_motion(tracks, t, options, workspace, m);
    if (!r.ok()) out.push_back({t, r.visible_points});
  }
  return out;
}

/// Object motion with each unknown frame scored at the motion of the last known frame before it
/// (the object taken to be where it was last seen): an explicit choice for tracks with unknown
/// frames, which object_motion refuses. Throws RewardError naming `what` when frame 0 is unknown
/// (nothing is known to hold) or for invalid options or tracks.
template <class Scalar>
[[nodiscard]] ObjectMotion<Scalar> object_motion_holding_unknown(const tracking::PointTracks<Scalar>& tracks, const MotionOptions& options = {},
                                                                 const std::string& what = "tracks") {
  detail::check_motion_inputs(tracks, options, what);
  MotionWorkspace<Scalar> workspace(tracks.num_points());
  set_first_frame(tracks, 0, options, workspace);
  ObjectMotion<Scalar> motion(3, tracks.num_frames());
  for (int t = 0; t < tracks.num_frames(); ++t) {
    const MotionResult r = frame_motion(tracks, t, options, workspace, motion.col(t));
    if (r.ok()) continue;
    if (t == 0)
      throw RewardError(what + ": field 'visible': frame 0 has " + std::to_string(r.visible_points) + " points visible, fewer than " +
                        std::to_string(options.points.min_visible_points) + ": no known position to hold");
    motion.col(t) = motion.col(t - 1);
  }
  return motion;
}

}  // namespace hudor::reward
