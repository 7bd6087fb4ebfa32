#pragma once
// A tracker that never leaves confident estimates where the object is not: the rigid tracker
// (rigid_tracker.hpp) while it follows the object, and, once it has lost it, the object's colour
// mask prompt (the one that found it in the first frame) searched afresh in every frame:
//  - tracked:    the rigid tracker follows the object (its visible points are its inliers);
//  - redetected: the rigid tracker lost the object and the prompt finds it within max_jump_px of
//                where it was last known. The points are moved with the mask's centroid (a
//                translation: the last known shape shifted so that its centroid keeps the offset
//                from the mask's centroid it had in the first frame), and the points that land on the mask
//                are visible, on the object as seen now; the rest are not. Once the mask is large
//                again (resume_fraction of the first frame's), point tracking restarts from there;
//  - unknown:    neither: no point is visible and every point keeps the last known estimate. A
//                consumer of the tracks tells an unknown frame by its visibility alone (no point
//                visible), and the rewards refuse such frames or score them only when asked
//                (reward/object_motion.hpp: unknown_frames, object_motion_holding_unknown).
// The rigid tracker alone keeps its own behaviour (the simulated learning loop depends on it).

#include <cmath>
#include <string>

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <hudor/tracking/mask.hpp>
#include <hudor/tracking/point_tracker.hpp>
#include <hudor/tracking/rigid_tracker.hpp>

namespace hudor::tracking {

/// Settings of the re-detection.
struct RedetectionOptions {
  HsvRange prompt;                 ///< the object's colour range (the first frame's mask prompt)
  int min_mask_pixels = 100;       ///< a smaller largest component is not taken for the object
  double max_jump_px = 60.0;       ///< a mask farther from the last known centroid is something else
  double resume_fraction = 0.6;    ///< mask area, relative to the first frame's, from which points are tracked again
  int on_mask_tolerance_px = 2;    ///< a moved point this close to the mask counts as on it
};

/// What the tracker knows about the object in the latest frame.
enum class ObjectFrameState { tracked, redetected, unknown };

[[nodiscard]] inline const char* to_string(ObjectFrameState s) {
  switch (s) {
    case ObjectFrameState::tracked: return "tracked";
    case ObjectFrameState::redetected: return "redetected";
    case ObjectFrameState::unknown: return "unknown";
  }
  return "?";
}

/// The rigid tracker with re-detection by the mask prompt and explicit unknown frames.
class RedetectingObjectTracker {
 public:
  using Frame = cv::Mat;

  /// Throws TrackingError naming the first option out of range.
  explicit RedetectingObjectTracker(RedetectionOptions options, RigidTrackerOptions rigid = {})
      : options_(options), rigid_options_(rigid), rigid_(rigid) {
    const auto bad = [](const std::string& field, double value) {
      throw TrackingError("RedetectionOptions: field '" + field + "' = " + std::to_string(value) + " is out of range");
    };
    if (options_.min_mask_pixels < 1) bad("min_mask_pixels", options_.min_mask_pixels);
    if (!(options_.max_jump_px > 0)) bad("max_jump_px", options_.max_jump_px);
    if (!(options_.resume_fraction > 0)) bad("resume_fraction", options_.resume_fraction);
    if (options_.on_mask_tolerance_px < 0) bad("on_mask_tolerance_px", options_.on_mask_tolerance_px);
  }

  void initialize(const cv::Mat& first_frame, const Eigen::Ref<const Eigen::Matrix2Xf>& queries_px) {
    rigid_ = RigidObjectTracker(rigid_options_);
    rigid_.initialize(first_frame, queries_px);
    positions_ = queries_px;
    visible_.setConstant(queries_px.cols(), true);
    const Found first = mask_of(first_frame);
    first_area_px_ = first.area;
    last_centroid_ = positions_.rowwise().mean();
    points_from_mask_ = first.area > 0 ? Eigen::Vector2f(last_centroid_ - first.centroid) : Eigen::Vector2f::Zero();
    following_ = true;
    state_ = ObjectFrameState::tracked;
  }

  void update(const cv::Mat& frame) {
    if (following_) {
      rigid_.update(frame);
      if (rigid_.status() == RigidTrackStatus::tracking) {
        positions_ = rigid_.positions();
        visible_ = rigid_.visible();
        last_centroid_ = positions_.rowwise().mean();
        state_ = ObjectFrameState::tracked;
        return;
      }
      following_ = false;  // lost: the prompt searches from this frame on
    }
    const Found found = mask_of(frame);
    const Eigen::Vector2f centroid = found.centroid + points_from_mask_;
    if (found.area < options_.min_mask_pixels || (centroid - last_centroid_).norm() > options_.max_jump_px) {
      visible_.setConstant(false);
      state_ = ObjectFrameState::unknown;
      return;
    }
    positions_.colwise() += centroid - last_centroid_;
    last_centroid_ = centroid;
    cv::Mat near;
    const int grow = options_.on_mask_tolerance_px;
    cv::dilate(found.mask, near, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * grow + 1, 2 * grow + 1)));
    for (Eigen::Index n = 0; n < positions_.cols(); ++n) {
      const int x = static_cast<int>(std::lround(positions_(0, n))), y = static_cast<int>(std::lround(positions_(1, n)));
      visible_(n) = x >= 0 && y >= 0 && x < near.cols && y < near.rows && near.at<std::uint8_t>(y, x) != 0;
    }
    state_ = ObjectFrameState::redetected;
    if (found.area >= options_.resume_fraction * first_area_px_) {
      rigid_ = RigidObjectTracker(rigid_options_);
      rigid_.initialize(frame, positions_);
      following_ = true;
    }
  }

  [[nodiscard]] const Eigen::Matrix2Xf& positions() const { return positions_; }
  [[nodiscard]] const Visibility& visible() const { return visible_; }
  [[nodiscard]] int num_points() const { return static_cast<int>(positions_.cols()); }
  [[nodiscard]] ObjectFrameState state() const { return state_; }
  [[nodiscard]] const RedetectionOptions& options() const { return options_; }

 private:
  struct Found {
    cv::Mat mask;
    int area = 0;
    Eigen::Vector2f centroid = Eigen::Vector2f::Zero();
  };

  // The prompt's largest component in frame (empty when no pixel matches).
  [[nodiscard]] Found mask_of(const cv::Mat& frame) const {
    Found f;
    f.mask = largest_component(hsv_in_range(frame, options_.prompt));
    const MaskCentroid c = mask_centroid(f.mask);
    f.area = c.pixels;
    if (c.centroid_px) f.centroid = c.centroid_px->cast<float>();
    return f;
  }

  RedetectionOptions options_;
  RigidTrackerOptions rigid_options_;
  RigidObjectTracker rigid_;
  Eigen::Matrix2Xf positions_;
  Visibility visible_;
  int first_area_px_ = 0;
  Eigen::Vector2f last_centroid_ = Eigen::Vector2f::Zero();  // of the points, where the object was last known
  Eigen::Vector2f points_from_mask_ = Eigen::Vector2f::Zero();  // the points' centroid less the mask's, first frame
  bool following_ = true;
  ObjectFrameState state_ = ObjectFrameState::tracked;
};

static_assert(PointTracker<RedetectingObjectTracker>);

}  // namespace hudor::tracking
