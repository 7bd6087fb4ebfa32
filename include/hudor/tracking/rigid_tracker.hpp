#pragma once
// A tracker for a rigid object under occlusion (the normal case: the robot's hand covers the object
// it pushes). Each frame:
//  1. the points still followed are tracked by Lucas-Kanade with the forward-backward and patch
//     checks, starting from a constant-velocity prediction;
//  2. the object's image motion over a short window (from window_frames back to now; similarity or
//     homography) is fitted with RANSAC to the points that passed; its inliers are the visible
//     points, at their measured positions. A short window keeps the model adequate when the object
//     also tilts out of the image plane, which one motion from the first frame cannot follow, and
//     is long enough for a point dragged along an occluder's edge to drift out of the inliers;
//  3. every other point is carried along with that motion and marked occluded;
//  4. carried points are re-acquired when they reappear: the patch each showed when last visible is
//     searched for within reacquire_limit_px of the carried position, and accepted when it matches
//     (the patch check of LucasKanadeOptions, with min_reacquire_correlation).
// When fewer than min_points follow the object, its motion is not estimated: status() says
// too_few_points, every point of that frame is invisible and keeps its last estimate (never a made-up
// position); the next frames search for every point afresh near its last estimate.

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <hudor/tracking/lucas_kanade.hpp>
#include <hudor/tracking/point_tracker.hpp>

namespace hudor::tracking {

/// The object's image motion over the window, fitted to the visible points.
enum class MotionModel {
  similarity,  ///< rotation, uniform scale, translation (4 dof): a card moving on a table
  homography,  ///< 8 dof: a planar face seen in perspective; needs more points
};

/// Settings of the rigid-object tracker.
struct RigidTrackerOptions {
  LucasKanadeOptions lucas_kanade{};
  MotionModel motion_model = MotionModel::similarity;
  int window_frames = 6;                   ///< the motion is fitted from this many frames back
  double ransac_threshold_px = 2.0;        ///< reprojection error of a RANSAC inlier over the window
  int min_points = 8;                      ///< fewest inliers for which the motion is trusted
  int reacquire_limit_px = 1;              ///< a re-acquired point lies this close to its carried position
  int search_radius_px = 8;                ///< search radius around last estimates once the object was lost
  double min_reacquire_correlation = 0.85; ///< patch correlation a re-acquired point needs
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

  /// Throws TrackingError naming the first option out of range.
  explicit RigidObjectTracker(RigidTrackerOptions options = {}) : options_(options) {
    internal::check_options(options_.lucas_kanade);
    const auto bad = [](const std::string& field, double value) {
      throw TrackingError("RigidTrackerOptions: field '" + field + "' = " + std::to_string(value) + " is out of range");
    };
    if (options_.window_frames < 1) bad("window_frames", options_.window_frames);
    if (!(options_.ransac_threshold_px > 0)) bad("ransac_threshold_px", options_.ransac_threshold_px);
    if (options_.min_points < 2) bad("min_points", options_.min_points);
    if (options_.reacquire_limit_px < 0) bad("reacquire_limit_px", options_.reacquire_limit_px);
    if (options_.search_radius_px < 0) bad("search_radius_px", options_.search_radius_px);
    if (!(options_.min_reacquire_correlation <= 1)) bad("min_reacquire_correlation", options_.min_reacquire_correlation);
  }

  /// Starts on the first frame from query points on the object (pixels, 2 x N), all visible.
  void initialize(const cv::Mat& first_frame, const Eigen::Ref<const Eigen::Matrix2Xf>& queries_px) {
    internal::check_frame(first_frame, cv::Size(), "RigidObjectTracker");
    internal::check_queries(queries_px, first_frame.size(), "RigidObjectTracker");
    size_ = first_frame.size();
    positions_ = queries_px;
    history_.clear();
    push_history();
    const auto count = static_cast<std::size_t>(queries_px.cols());
    visible_.setConstant(queries_px.cols(), true);
    followed_.assign(count, 1);
    templates_.assign(count, cv::Mat());
    previous_.build(first_frame, options_.lucas_kanade);
    for (std::size_t n = 0; n < count; ++n) store_template(n, previous_.grey);
    model_ = cv::Matx33d::eye();
    status_ = RigidTrackStatus::tracking;
  }

  /// Tracks the object into the next frame.
  void update(const cv::Mat& frame) {
    internal::check_frame(frame, size_, "RigidObjectTracker");
    current_.build(frame, options_.lucas_kanade);
    const auto count = static_cast<std::size_t>(positions_.cols());
    const Eigen::Matrix2Xf& last = history_.back();

    // 1. Lucas-Kanade for the points still followed, from a constant-velocity prediction.
    pass_.from.clear();
    pass_.to.clear();
    active_.clear();
    for (std::size_t n = 0; n < count; ++n) {
      if (!followed_[n]) continue;
      const auto col = static_cast<Eigen::Index>(n);
      const Eigen::Vector2f velocity =
          history_.size() >= 2 ? Eigen::Vector2f(last.col(col) - history_[history_.size() - 2].col(col)) : Eigen::Vector2f::Zero();
      pass_.from.emplace_back(last(0, col), last(1, col));
      pass_.to.emplace_back(last(0, col) + velocity.x(), last(1, col) + velocity.y());
      active_.push_back(static_cast<int>(n));
    }
    pass_.run(previous_, current_, options_.lucas_kanade, true, options_.lucas_kanade.min_patch_correlation);
    measured_.assign(count, 0);
    const bool was_lost = status_ == RigidTrackStatus::too_few_points;
    for (std::size_t i = 0; i < active_.size(); ++i) {
      if (!pass_.ok(i)) continue;
      const auto n = static_cast<std::size_t>(active_[i]);
      // Points followed while the object was lost may have slid onto something else: they count
      // again only if they still look as they did when last visible.
      if (was_lost && !matches_template(n, pass_.to[i])) continue;
      measured_[n] = 1;
      set_point(n, pass_.to[i]);
    }

    // 2. The motion since the window's first frame. When too few points are measured (the object
    // was lost, or is being uncovered), search for every other point near its last estimate first.
    bool motion_known = estimate_motion();
    if (!motion_known) {
      reacquire(measured_, options_.search_radius_px);
      motion_known = estimate_motion();
    }
    if (!motion_known) {
      status_ = RigidTrackStatus::too_few_points;
      visible_.setConstant(false);
      for (std::size_t n = 0; n < count; ++n)
        if (!measured_[n]) positions_.col(static_cast<Eigen::Index>(n)) = last.col(static_cast<Eigen::Index>(n));
      followed_ = measured_;  // keep following what is still measured; the rest keep their last estimate
      history_.clear();       // the motion restarts from the next frame it is known in
      push_history();
      std::swap(previous_, current_);
      return;
    }
    status_ = RigidTrackStatus::tracking;

    // 3. Inliers are visible at their measured positions; the rest ride along with the motion.
    const Eigen::Matrix2Xf& base = history_.front();
    for (std::size_t n = 0; n < count; ++n) {
      followed_[n] = measured_[n] && inlier_[n] ? 1 : 0;
      if (!followed_[n]) {
        const auto col = static_cast<Eigen::Index>(n);
        set_point(n, apply(model_, cv::Point2f(base(0, col), base(1, col))));
      }
    }

    // 4. Re-acquisition of the carried points near where the motion puts them.
    reacquire(followed_, options_.reacquire_limit_px);
    for (std::size_t n = 0; n < count; ++n) {
      visible_(static_cast<Eigen::Index>(n)) = followed_[n] != 0;
      if (followed_[n]) store_template(n, current_.grey);
    }
    push_history();
    std::swap(previous_, current_);
  }

  [[nodiscard]] const Eigen::Matrix2Xf& positions() const { return positions_; }
  [[nodiscard]] const Visibility& visible() const { return visible_; }
  [[nodiscard]] int num_points() const { return static_cast<int>(positions_.cols()); }
  [[nodiscard]] RigidTrackStatus status() const { return status_; }
  /// The last estimated motion (3 x 3, pixels), from the window's first frame to the frame the
  /// object was last tracked in.
  [[nodiscard]] const cv::Matx33d& motion() const { return model_; }
  [[nodiscard]] const RigidTrackerOptions& options() const { return options_; }

 private:
  [[nodiscard]] cv::Point2f point(std::size_t n) const {
    return {positions_(0, static_cast<Eigen::Index>(n)), positions_(1, static_cast<Eigen::Index>(n))};
  }
  void set_point(std::size_t n, const cv::Point2f& p) { positions_.col(static_cast<Eigen::Index>(n)) << p.x, p.y; }

  static cv::Point2f apply(const cv::Matx33d& m, const cv::Point2f& p) {
    const cv::Vec3d q = m * cv::Vec3d(p.x, p.y, 1.0);
    return {static_cast<float>(q[0] / q[2]), static_cast<float>(q[1] / q[2])};
  }

  void store_template(std::size_t n, const cv::Mat& grey) {
    const int side = options_.lucas_kanade.patch_px;
    cv::getRectSubPix(grey, cv::Size(side, side), point(n), templates_[n], CV_32F);
  }

  // Fits the motion from the window's first frame to now to the measured points; marks RANSAC's
  // inliers. Over several frames a point dragged by an occluder's edge drifts beyond the RANSAC
  // threshold even when each single step of its drift is within it.
  bool estimate_motion() {
    const auto count = static_cast<std::size_t>(positions_.cols());
    const Eigen::Matrix2Xf& base = history_.front();
    src_.clear();
    dst_.clear();
    index_.clear();
    for (std::size_t n = 0; n < count; ++n) {
      if (!measured_[n]) continue;
      src_.emplace_back(base(0, static_cast<Eigen::Index>(n)), base(1, static_cast<Eigen::Index>(n)));
      dst_.push_back(point(n));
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
    model_ = m;
    return true;
  }

  void push_history() {
    history_.push_back(positions_);
    while (static_cast<int>(history_.size()) > std::max(1, options_.window_frames)) history_.pop_front();
  }

  // Whether the current frame around p looks like point n's patch when it was last visible.
  bool matches_template(std::size_t n, const cv::Point2f& p) {
    const int side = options_.lucas_kanade.patch_px;
    cv::getRectSubPix(current_.grey, cv::Size(side, side), p, patch_, CV_32F);
    return patch_match_.alike(templates_[n], patch_, options_.lucas_kanade, options_.min_reacquire_correlation);
  }

  // Searches the current frame for the stored patch of each point with found[n] == 0, within
  // radius_px of its current estimate; marks and moves those that match. Returns how many.
  int reacquire(std::vector<unsigned char>& found, int radius_px) {
    const auto& lk = options_.lucas_kanade;
    const int side = lk.patch_px;
    const float margin = 0.5f * static_cast<float>(side) + static_cast<float>(radius_px);
    int reacquired = 0;
    for (std::size_t n = 0; n < found.size(); ++n) {
      if (found[n]) continue;
      const cv::Point2f guess = point(n);
      if (guess.x < margin || guess.y < margin || guess.x > size_.width - 1 - margin ||
          guess.y > size_.height - 1 - margin)
        continue;
      // Best sum of squared differences over whole-pixel shifts, refined by a parabola through it.
      cv::getRectSubPix(current_.grey, cv::Size(side + 2 * radius_px, side + 2 * radius_px), guess, region_, CV_32F);
      cv::matchTemplate(region_, templates_[n], scores_, cv::TM_SQDIFF);
      cv::Point best;
      cv::minMaxLoc(scores_, nullptr, nullptr, &best, nullptr);
      const auto refine = [&](float minus, float centre, float plus) {
        const float curvature = minus - 2 * centre + plus;
        return curvature > 0 ? 0.5f * (minus - plus) / curvature : 0.0f;
      };
      cv::Point2f offset(static_cast<float>(best.x - radius_px), static_cast<float>(best.y - radius_px));
      if (best.x > 0 && best.x < scores_.cols - 1)
        offset.x += refine(scores_.at<float>(best.y, best.x - 1), scores_.at<float>(best.y, best.x),
                           scores_.at<float>(best.y, best.x + 1));
      if (best.y > 0 && best.y < scores_.rows - 1)
        offset.y += refine(scores_.at<float>(best.y - 1, best.x), scores_.at<float>(best.y, best.x),
                           scores_.at<float>(best.y + 1, best.x));
      const cv::Point2f candidate = guess + offset;
      if (!matches_template(n, candidate)) continue;
      set_point(n, candidate);
      found[n] = 1;
      ++reacquired;
    }
    return reacquired;
  }

  RigidTrackerOptions options_;
  cv::Size size_;
  Eigen::Matrix2Xf positions_;
  std::deque<Eigen::Matrix2Xf> history_;  // positions in the window's frames, the last frame last
  Visibility visible_;
  std::vector<unsigned char> followed_, measured_, inlier_, ransac_inliers_;
  std::vector<cv::Mat> templates_;  // each point's patch when last visible
  internal::Pyramid previous_, current_;
  internal::ForwardBackwardPass pass_;
  internal::PatchMatch patch_match_;
  std::vector<int> active_, index_;
  std::vector<cv::Point2f> src_, dst_;
  cv::Mat region_, scores_, patch_;
  cv::Matx33d model_ = cv::Matx33d::eye();
  RigidTrackStatus status_ = RigidTrackStatus::tracking;
};

static_assert(PointTracker<RigidObjectTracker>);

}  // namespace hudor::tracking
