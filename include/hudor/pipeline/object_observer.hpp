#pragma once
// The tracker adapter of a rollout: the object's colour mask in the first frame gives the query
// points, a point tracker follows them frame by frame as the episode runs (HuDOR tracks online,
// at the control rate), and the adapter keeps the T x N tracks for the reward and the observation
// features the residual policy sees (the object's centroid and its motion since the first frame,
// both normalised by the image size). Also: where a detected object sits on the table, for the
// spatial-generalisation offset.
//
// Optionally a support: the body the object moves against (the music box's box under its lid).
// Its own colour mask gives its own points, a second tracker follows them, and the object's
// tracks are kept relative to the support's image translation since the first frame (each
// frame's object points minus the shift of the support points' centroid): the object's motion
// on its support, which a push of the whole body does not produce. Rotation terms are unchanged
// by a common shift.

#include <numbers>
#include <optional>
#include <string>
#include <utility>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "hudor/env/environment.hpp"
#include "hudor/pipeline/error.hpp"
#include "hudor/reward/object_motion.hpp"
#include "hudor/tracking/mask.hpp"
#include "hudor/tracking/point_tracker.hpp"
#include "hudor/tracking/query_points.hpp"

namespace hudor::pipeline {

/// How the object is found and followed.
struct ObjectObserverOptions {
  tracking::HsvRange mask_hsv;  ///< the colour-mask prompt of the first frame
  int grid_size = tracking::k_default_grid_size;  ///< query grid (grid_query_points)
  int min_mask_pixels = 50;     ///< a smaller first-frame mask means the object was not found
  /// The points of the observation's motion, the rewards' selection (RewardSettings::points).
  reward::PointSelection points{};
  /// The support's colour-mask prompt (the task's object.support_mask_hsv); unset: no support,
  /// the tracks are the object's image positions.
  std::optional<tracking::HsvRange> support_mask_hsv;
};

/// The mask of `hsv` in a first frame (BGR); throws PipelineError naming `what`, the body
/// ("object", "support") and its task field when it holds fewer than min_pixels pixels.
[[nodiscard]] inline cv::Mat colour_mask(const cv::Mat& bgr, const tracking::HsvRange& hsv, int min_pixels, const std::string& what,
                                         const std::string& body, const std::string& field) {
  cv::Mat mask;
  try {
    mask = tracking::HsvSegmenter(hsv).segment(bgr);
  } catch (const hudor::Error& e) {
    throw PipelineError(what + ": the " + body + " is not in view or field '" + field + "' misses it: " + e.what());
  }
  const int pixels = cv::countNonZero(mask);
  if (pixels < min_pixels)
    throw PipelineError(what + ": the " + body + " mask of the first frame has " + std::to_string(pixels) + " pixels (fewer than " +
                        std::to_string(min_pixels) + "): the " + body + " is not in view or field '" + field + "' misses it");
  return mask;
}

/// The object mask of a first frame (BGR); throws PipelineError naming `what` when it holds fewer
/// than min_mask_pixels pixels (the object is not in view, or the prompt is wrong).
[[nodiscard]] inline cv::Mat object_mask(const cv::Mat& bgr, const ObjectObserverOptions& options, const std::string& what) {
  return colour_mask(bgr, options.mask_hsv, options.min_mask_pixels, what, "object", "mask_hsv");
}

/// The mask's centroid (px).
[[nodiscard]] inline Eigen::Vector2d mask_centroid_px(const cv::Mat& mask) {
  const tracking::MaskCentroid c = tracking::mask_centroid(mask);
  if (!c.centroid_px) throw PipelineError("mask_centroid_px: empty mask");
  return *c.centroid_px;
}

/// The world point (m) where the camera ray through pixel px meets the horizontal plane z = plane_z_m
/// (world z up). Throws PipelineError if the ray does not point down at the plane.
[[nodiscard]] inline Eigen::Vector3d back_project_to_plane(const env::CameraInfo& camera, const Eigen::Vector2d& px, double plane_z_m) {
  const env::CameraIntrinsics& k = camera.intrinsics;
  const Eigen::Vector3d ray_c((px.x() - k.cx_px) / k.fx_px, (px.y() - k.cy_px) / k.fy_px, 1.0);
  const Eigen::Vector3d ray_w = camera.H_CW.linear() * ray_c;
  const Eigen::Vector3d origin = camera.H_CW.translation();
  if (!(ray_w.z() < 0) || !(origin.z() > plane_z_m))
    throw PipelineError("back_project_to_plane: the ray through pixel (" + std::to_string(px.x()) + ", " + std::to_string(px.y()) +
                        ") does not meet the plane z = " + std::to_string(plane_z_m) + " m in front of the camera");
  const double s = (plane_z_m - origin.z()) / ray_w.z();
  return origin + s * ray_w;
}

/// Follows one object through an episode with Tracker (a tracking::PointTracker on BGR cv::Mat).
/// begin() finds the object and starts the tracks; add() tracks the next frame. The tracks and
/// the per-frame features are preallocated for max_frames. With options.support_mask_hsv set, the
/// support's tracker (support_tracker) follows the support, and the tracks are relative to it.
template <tracking::PointTracker Tracker>
class ObjectObserver {
 public:
  ObjectObserver(Tracker tracker, ObjectObserverOptions options, int max_frames, std::optional<Tracker> support_tracker = std::nullopt)
      : tracker_(std::move(tracker)), support_tracker_(std::move(support_tracker)), options_(std::move(options)), max_frames_(max_frames) {
    if (max_frames < 1) throw PipelineError("ObjectObserver: max_frames = " + std::to_string(max_frames) + " must be at least 1");
    if (options_.grid_size < 2) throw PipelineError("ObjectObserverOptions: field 'grid_size' = " + std::to_string(options_.grid_size));
    if (options_.support_mask_hsv.has_value() != support_tracker_.has_value())
      throw PipelineError(options_.support_mask_hsv ? "ObjectObserver: field 'support_mask_hsv' is set but no support tracker was given"
                                                    : "ObjectObserver: a support tracker was given without field 'support_mask_hsv'");
  }

  /// Finds the object in the first frame (BGR) and starts the tracks; `what` names the episode in errors.
  void begin(const cv::Mat& first_bgr, const std::string& what) {
    const cv::Mat mask = object_mask(first_bgr, options_, what);
    centroid_px_ = mask_centroid_px(mask);
    const Eigen::Matrix2Xf queries = query_points(mask, what, "object");
    tracker_.initialize(first_bgr, queries);
    if (support_tracker_) {
      const cv::Mat support = colour_mask(first_bgr, *options_.support_mask_hsv, options_.min_mask_pixels, what, "support", "support_mask_hsv");
      support_tracker_->initialize(first_bgr, query_points(support, what, "support"));
      support_start_ = support_tracker_->positions().rowwise().mean();
    }
    width_ = first_bgr.cols;
    height_ = first_bgr.rows;
    tracks_ = tracking::PointTracksf(max_frames_, static_cast<int>(queries.cols()));
    workspace_ = reward::MotionWorkspace<float>(static_cast<int>(queries.cols()));
    frames_ = 0;
    what_ = what;
    record();
  }

  /// Tracks the next frame (BGR); record = false follows it without keeping it (e.g. the frames
  /// while the hand approaches). Throws PipelineError past max_frames recorded frames.
  void add(const cv::Mat& bgr, bool record_frame = true) {
    if (record_frame && frames_ >= max_frames_) throw PipelineError(what_ + ": more than " + std::to_string(max_frames_) + " frames to track");
    tracker_.update(bgr);
    if (support_tracker_) support_tracker_->update(bgr);
    if (record_frame) record();
  }

  /// Restarts the record at the latest tracked frame, which becomes frame 0 (the motion's
  /// reference): the object is found and tracked from an unoccluded view, and the episode starts
  /// once the hand has arrived. The support's reference moves to this frame too.
  void rebase() {
    frames_ = 0;
    if (support_tracker_) support_start_ = support_tracker_->positions().rowwise().mean();
    record();
  }

  /// The tracks so far (frames() x N).
  [[nodiscard]] tracking::PointTracksf tracks() const {
    tracking::PointTracksf out(frames_, tracks_.num_points());
    out.positions = tracks_.positions.leftCols(static_cast<Eigen::Index>(frames_) * tracks_.num_points());
    out.visible = tracks_.visible.topRows(frames_);
    return out;
  }
  [[nodiscard]] int frames() const { return frames_; }
  [[nodiscard]] int num_points() const { return tracks_.num_points(); }
  /// The support's image translation (px) of the latest frame since the first (zero without a support).
  [[nodiscard]] const Eigen::Vector2f& support_shift_px() const { return support_shift_; }
  /// The first frame's mask centroid (px).
  [[nodiscard]] const Eigen::Vector2d& first_centroid_px() const { return centroid_px_; }
  /// The centroid of the latest frame's point estimates, normalised by the image size (x / width, y / height).
  [[nodiscard]] const Eigen::Vector2f& centroid() const { return centroid_; }
  /// The object motion of the latest frame since the first (normalised translation x, y; rotation term).
  [[nodiscard]] const Eigen::Vector3f& motion() const { return motion_; }
  /// False when the latest frame had too few points visible for a motion (motion() then holds the last good one).
  [[nodiscard]] bool motion_ok() const { return motion_ok_; }
  [[nodiscard]] reward::MotionOptions motion_options() const {
    reward::MotionOptions m;
    m.points = options_.points;
    m.normalisation = reward::ImageNormalisation{static_cast<double>(width_), static_cast<double>(height_), 2.0 * std::numbers::pi};
    return m;
  }

 private:
  /// The query grid of a first frame's mask of `body`; throws PipelineError when it has too few points.
  [[nodiscard]] Eigen::Matrix2Xf query_points(const cv::Mat& mask, const std::string& what, const std::string& body) const {
    Eigen::Matrix2Xf queries = tracking::grid_query_points(mask, options_.grid_size);
    if (queries.cols() < options_.points.min_visible_points)
      throw PipelineError(what + ": " + std::to_string(queries.cols()) + " query points on the " + body + ", fewer than " +
                          std::to_string(options_.points.min_visible_points) + " (raise field 'grid_size')");
    return queries;
  }

  void record() {
    const int t = frames_++;
    if (support_tracker_) support_shift_ = support_tracker_->positions().rowwise().mean() - support_start_;
    tracks_.frame(t) = tracker_.positions().colwise() - support_shift_;
    tracks_.visible.row(t) = tracker_.visible().transpose();
    // The centroid of every point's estimate: occluded points at the tracker's estimates (the rigid
    // tracker carries them with the object's fitted motion), as the rewards score them.
    const Eigen::Vector2f mean = tracks_.frame(t).rowwise().mean();
    centroid_ = Eigen::Vector2f(mean.x() / static_cast<float>(width_), mean.y() / static_cast<float>(height_));
    // The motion of this frame against the first, whose sums are prepared once per record.
    if (t == 0) reward::set_first_frame(tracks_, 0, motion_options(), workspace_);
    Eigen::Vector3f m = Eigen::Vector3f::Zero();
    const reward::MotionResult result = reward::frame_motion(tracks_, t, motion_options(), workspace_, m);
    motion_ok_ = result.ok();
    if (motion_ok_) motion_ = m;
  }

  Tracker tracker_;
  std::optional<Tracker> support_tracker_;
  ObjectObserverOptions options_;
  int max_frames_;
  int frames_ = 0;
  int width_ = 0, height_ = 0;
  std::string what_;
  tracking::PointTracksf tracks_;
  reward::MotionWorkspace<float> workspace_;
  Eigen::Vector2d centroid_px_ = Eigen::Vector2d::Zero();
  Eigen::Vector2f support_start_ = Eigen::Vector2f::Zero(), support_shift_ = Eigen::Vector2f::Zero();
  Eigen::Vector2f centroid_ = Eigen::Vector2f::Zero();
  Eigen::Vector3f motion_ = Eigen::Vector3f::Zero();
  bool motion_ok_ = true;
};

}  // namespace hudor::pipeline
