#pragma once
// A tracker for a rigid object under occlusion (the normal case: the robot's hand covers the object
// it pushes). Each frame:
//  1. the points still followed are tracked by Lucas-Kanade with the forward-backward and patch
//     checks, starting from a constant-velocity prediction;
//  2. the object's 2-D motion from the first frame (similarity or homography) is fitted with RANSAC
//     to those that passed; RANSAC's inliers are the visible points, at their measured positions;
//  3. every other point is carried along with the motion (position = motion(query), not visible);
//  4. carried points are re-acquired when they reappear: tracked from the first frame to the
//     motion's prediction, accepted when the forward-backward check passes, the result lies within
//     reacquire_limit_px of the prediction and the patch still looks like the first frame's
//     (normalised cross-correlation at least min_reacquire_correlation).
// When fewer than min_points follow the motion, it is not estimated: status() says too_few_points,
// every point of that frame is invisible, and positions are the last estimates, never made up.
// Then every point is searched for afresh near its last estimate; RANSAC keeps those that agree.

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Core>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <hudor/tracking/lucas_kanade.hpp>
#include <hudor/tracking/point_tracker.hpp>

namespace hudor::tracking {

/// The object's image motion fitted to the visible points.
enum class MotionModel {
  similarity,  ///< rotation, uniform scale, translation (4 dof): a card moving on a table
  homography,  ///< 8 dof: a planar face seen in perspective; needs more points
};

/// Settings of the rigid-object tracker.
struct RigidTrackerOptions {
  LucasKanadeOptions lucas_kanade{};
  MotionModel motion_model = MotionModel::similarity;
  double ransac_threshold_px = 2.0;        ///< reprojection error of a RANSAC inlier
  int min_points = 8;                      ///< fewest inliers for which the motion is trusted
  float reacquire_limit_px = 2.0f;         ///< a re-acquired point lies this close to the prediction
  double min_reacquire_correlation = 0.8;  ///< its patch's correlation with the first frame's
};

/// What the last update could say about the object.
enum class RigidTrackStatus {
  tracking,        ///< motion estimated; visible points are its inliers
  too_few_points,  ///< too few points follow the object: motion unknown, every point invisible
};

/// Rigid-object tracker with occlusion carry-over and re-acquisition (a PointTracker on cv::Mat).
class RigidObjectTracker {
 public:
  using Frame = cv::Mat;

  explicit RigidObjectTracker(RigidTrackerOptions options = {}) : options_(options) {}

  /// Starts on the first frame from query points on the object (pixels, 2 x N), all visible.
  void initialize(const cv::Mat& first_frame, const Eigen::Ref<const Eigen::Matrix2Xf>& queries_px) {
    internal::check_frame(first_frame, cv::Size(), "RigidObjectTracker");
    internal::check_queries(queries_px, first_frame.size(), "RigidObjectTracker");
    size_ = first_frame.size();
    queries_ = queries_px;
    positions_ = queries_px;
    visible_.setConstant(queries_px.cols(), true);
    followed_.assign(static_cast<std::size_t>(queries_px.cols()), 1);
    first_.build(first_frame, options_.lucas_kanade);
    previous_.build(first_frame, options_.lucas_kanade);  // its own buffers: first_ must stay untouched
    motion_ = previous_motion_ = cv::Matx33d::eye();
    velocity_known_ = false;
    status_ = RigidTrackStatus::tracking;
  }

  /// Tracks the object into the next frame.
  void update(const cv::Mat& frame) {
    internal::check_frame(frame, size_, "RigidObjectTracker");
    current_.build(frame, options_.lucas_kanade);
    const auto count = static_cast<std::size_t>(queries_.cols());

    // 1. Lucas-Kanade for the points still followed, from where the last frame's motion would take
    // them (constant velocity), so that the pyramid has less to find.
    pass_.from.clear();
    pass_.to.clear();
    active_.clear();
    for (std::size_t n = 0; n < count; ++n) {
      if (!followed_[n]) continue;
      const auto col = static_cast<Eigen::Index>(n);
      pass_.from.emplace_back(positions_(0, col), positions_(1, col));
      const Eigen::Vector2f step =
          velocity_known_ ? Eigen::Vector2f(predict(motion_, col) - predict(previous_motion_, col)) : Eigen::Vector2f::Zero();
      pass_.to.emplace_back(positions_(0, col) + step.x(), positions_(1, col) + step.y());
      active_.push_back(static_cast<int>(n));
    }
    pass_.run(previous_, current_, options_.lucas_kanade, true);
    measured_.assign(count, 0);
    for (std::size_t i = 0; i < active_.size(); ++i) {
      const auto n = static_cast<std::size_t>(active_[i]);
      if (!pass_.ok(i)) continue;
      measured_[n] = 1;
      positions_.col(static_cast<Eigen::Index>(n)) << pass_.to[i].x, pass_.to[i].y;
    }

    // 2. The motion from the first frame, fitted to the measured points. When too few are left,
    // try to re-acquire the others where they were last estimated (an object uncovered in place).
    // The stale estimates only seed the search: RANSAC then keeps the points that agree.
    const cv::Matx33d last_motion = motion_;
    const bool was_tracking = status_ == RigidTrackStatus::tracking;
    bool motion_known = estimate_motion();
    if (!motion_known && reacquire(measured_, std::numeric_limits<float>::infinity()) > 0)
      motion_known = estimate_motion();
    velocity_known_ = motion_known && was_tracking;
    previous_motion_ = last_motion;
    if (!motion_known) {
      status_ = RigidTrackStatus::too_few_points;
      visible_.setConstant(false);
      followed_ = measured_;  // keep following what is still measured; the rest keep their last estimate
      std::swap(previous_, current_);
      return;
    }
    status_ = RigidTrackStatus::tracking;

    // 3. Inliers are visible at their measured positions; the rest ride along with the motion.
    for (std::size_t n = 0; n < count; ++n) {
      const bool keep = measured_[n] && inlier_[n];
      followed_[n] = keep ? 1 : 0;
      if (!keep) positions_.col(static_cast<Eigen::Index>(n)) = predict(motion_, static_cast<Eigen::Index>(n));
    }

    // 4. Re-acquisition of the carried points where the motion puts them.
    reacquire(followed_, options_.reacquire_limit_px);
    for (std::size_t n = 0; n < count; ++n) visible_(static_cast<Eigen::Index>(n)) = followed_[n] != 0;
    std::swap(previous_, current_);
  }

  [[nodiscard]] const Eigen::Matrix2Xf& positions() const { return positions_; }
  [[nodiscard]] const Visibility& visible() const { return visible_; }
  [[nodiscard]] int num_points() const { return static_cast<int>(positions_.cols()); }
  [[nodiscard]] RigidTrackStatus status() const { return status_; }
  /// The last estimated motion, first frame to current (3 x 3, pixels; a similarity has last row 0 0 1).
  [[nodiscard]] const cv::Matx33d& motion() const { return motion_; }
  [[nodiscard]] const RigidTrackerOptions& options() const { return options_; }

 private:
  // Where `motion` takes query n.
  [[nodiscard]] Eigen::Vector2f predict(const cv::Matx33d& motion, Eigen::Index n) const {
    const cv::Vec3d p = motion * cv::Vec3d(queries_(0, n), queries_(1, n), 1.0);
    return {static_cast<float>(p[0] / p[2]), static_cast<float>(p[1] / p[2])};
  }

  bool estimate_motion() {
    const auto count = static_cast<std::size_t>(queries_.cols());
    src_.clear();
    dst_.clear();
    index_.clear();
    for (std::size_t n = 0; n < count; ++n) {
      if (!measured_[n]) continue;
      src_.emplace_back(queries_(0, n), queries_(1, n));
      dst_.emplace_back(positions_(0, n), positions_(1, n));
      index_.push_back(static_cast<int>(n));
    }
    inlier_.assign(count, 0);
    const int needed = std::max(options_.min_points, options_.motion_model == MotionModel::homography ? 4 : 2);
    if (static_cast<int>(src_.size()) < needed) return false;
    cv::Mat model;
    if (options_.motion_model == MotionModel::similarity)
      model = cv::estimateAffinePartial2D(src_, dst_, ransac_inliers_, cv::RANSAC, options_.ransac_threshold_px);
    else
      model = cv::findHomography(src_, dst_, cv::RANSAC, options_.ransac_threshold_px, ransac_inliers_);
    if (model.empty()) return false;
    int inliers = 0;
    for (std::size_t i = 0; i < index_.size(); ++i)
      if (ransac_inliers_[i]) {
        inlier_[static_cast<std::size_t>(index_[i])] = 1;
        ++inliers;
      }
    if (inliers < needed) return false;
    cv::Matx33d m = cv::Matx33d::eye();
    for (int r = 0; r < model.rows; ++r)
      for (int c = 0; c < 3; ++c) m(r, c) = model.at<double>(r, c);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        if (!std::isfinite(m(r, c))) return false;
    motion_ = m;
    return true;
  }

  // Tries to find each point with found[n] == 0 within limit_px of its current estimate, tracking
  // it from the first frame; marks and moves those found. Returns how many were found.
  int reacquire(std::vector<unsigned char>& found, float limit_px) {
    const auto count = static_cast<std::size_t>(queries_.cols());
    const float half_patch = 0.5f * static_cast<float>(options_.lucas_kanade.patch_px);
    const auto well_inside = [&](const cv::Point2f& p) {
      return p.x >= half_patch && p.y >= half_patch && p.x <= size_.width - 1 - half_patch &&
             p.y <= size_.height - 1 - half_patch;
    };
    reacquire_pass_.from.clear();
    reacquire_pass_.to.clear();
    active_.clear();
    for (std::size_t n = 0; n < count; ++n) {
      if (found[n]) continue;
      const auto col = static_cast<Eigen::Index>(n);
      const cv::Point2f guess(positions_(0, col), positions_(1, col));
      if (!well_inside(guess)) continue;
      reacquire_pass_.from.emplace_back(queries_(0, col), queries_(1, col));
      reacquire_pass_.to.push_back(guess);
      active_.push_back(static_cast<int>(n));
    }
    if (active_.empty()) return 0;
    LucasKanadeOptions lk = options_.lucas_kanade;
    lk.min_patch_correlation = options_.min_reacquire_correlation;  // against the first frame
    reacquire_pass_.run(first_, current_, lk, true);
    const float limit_sq = limit_px * limit_px;
    int reacquired = 0;
    for (std::size_t i = 0; i < active_.size(); ++i) {
      if (!reacquire_pass_.ok(i)) continue;
      const auto col = static_cast<Eigen::Index>(active_[i]);
      const cv::Point2f point = reacquire_pass_.to[i];
      const cv::Point2f d = point - cv::Point2f(positions_(0, col), positions_(1, col));
      if (d.dot(d) > limit_sq || !well_inside(point)) continue;
      positions_.col(col) << point.x, point.y;
      found[static_cast<std::size_t>(col)] = 1;
      ++reacquired;
    }
    return reacquired;
  }

  RigidTrackerOptions options_;
  cv::Size size_;
  Eigen::Matrix2Xf queries_, positions_;
  Visibility visible_;
  std::vector<unsigned char> followed_, measured_, inlier_, ransac_inliers_;
  internal::Pyramid first_, previous_, current_;
  internal::ForwardBackwardPass pass_, reacquire_pass_;
  std::vector<int> active_, index_;
  std::vector<cv::Point2f> src_, dst_;
  cv::Matx33d motion_ = cv::Matx33d::eye(), previous_motion_ = cv::Matx33d::eye();
  bool velocity_known_ = false;
  RigidTrackStatus status_ = RigidTrackStatus::tracking;
};

static_assert(PointTracker<RigidObjectTracker>);

}  // namespace hudor::tracking
