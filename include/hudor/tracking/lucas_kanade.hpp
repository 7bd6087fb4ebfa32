#pragma once
// Pyramidal Lucas-Kanade (OpenCV's calcOpticalFlowPyrLK) with a forward-backward check: a point is
// tracked from the previous frame to this one and back, and stays visible only when it returns
// within forward_backward_limit_px of where it started and its patch still looks as it did (a
// patch replaced or covered in one step fails). A point that fails once is lost for good:
// it keeps its last position, is marked invisible, and is never re-seeded elsewhere (the rigid
// tracker in rigid_tracker.hpp is the one that re-acquires points).

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <hudor/tracking/point_tracker.hpp>
#include <hudor/tracking/error.hpp>

namespace hudor::tracking {

/// Settings of the pyramidal Lucas-Kanade step and its forward-backward check.
struct LucasKanadeOptions {
  int window_px = 21;                        ///< side of the square patch matched at each level
  int pyramid_levels = 2;                    ///< levels above the full image (OpenCV's maxLevel); more
                                             ///< follow faster motion, but coarse windows then span
                                             ///< occluder edges that drag every point along
  int max_iterations = 30;                   ///< per level
  double epsilon_px = 0.01;                  ///< per-level stop when an update is below this
  double min_eigen_threshold = 1e-4;         ///< OpenCV's test that a patch has texture to follow
  float forward_backward_limit_px = 1.0f;    ///< largest round-trip error of a visible point
  // The patch check: the patches before and after a step match when their normalised
  // cross-correlation reaches min_patch_correlation (robust to lighting) or, for a flat patch (grey
  // level deviation below flat_patch_std, no defined correlation), when their mean absolute
  // difference stays within max_patch_difference.
  int patch_px = 11;                    ///< side of the compared patches
  double min_patch_correlation = 0.7;   ///< -1 turns the patch check off
  double flat_patch_std = 6.0;          ///< grey levels
  double max_patch_difference = 12.0;   ///< grey levels
};

namespace internal {

inline void check_options(const LucasKanadeOptions& o) {
  const auto bad = [](const std::string& field, double value) {
    throw TrackingError("LucasKanadeOptions: field '" + field + "' = " + std::to_string(value) + " is out of range");
  };
  if (o.window_px < 3) bad("window_px", o.window_px);
  if (o.pyramid_levels < 0) bad("pyramid_levels", o.pyramid_levels);
  if (o.max_iterations < 1) bad("max_iterations", o.max_iterations);
  if (!(o.epsilon_px > 0)) bad("epsilon_px", o.epsilon_px);
  if (!(o.min_eigen_threshold >= 0)) bad("min_eigen_threshold", o.min_eigen_threshold);
  if (!(o.forward_backward_limit_px > 0)) bad("forward_backward_limit_px", o.forward_backward_limit_px);
  if (o.patch_px < 3) bad("patch_px", o.patch_px);
  if (!(o.min_patch_correlation <= 1)) bad("min_patch_correlation", o.min_patch_correlation);
  if (!(o.flat_patch_std >= 0)) bad("flat_patch_std", o.flat_patch_std);
  if (!(o.max_patch_difference >= 0)) bad("max_patch_difference", o.max_patch_difference);
}

inline void check_frame(const cv::Mat& frame, const cv::Size& expected, const char* who) {
  if (frame.empty() || frame.depth() != CV_8U || (frame.channels() != 1 && frame.channels() != 3))
    throw TrackingError(std::string(who) + ": frames must be non-empty 8-bit grey or BGR images");
  if (expected != cv::Size() && frame.size() != expected)
    throw TrackingError(std::string(who) + ": frame is " + std::to_string(frame.cols) + "x" +
                        std::to_string(frame.rows) + " but the first frame was " +
                        std::to_string(expected.width) + "x" + std::to_string(expected.height));
}

inline void check_queries(const Eigen::Ref<const Eigen::Matrix2Xf>& queries_px, const cv::Size& size, const char* who) {
  if (queries_px.cols() == 0) throw TrackingError(std::string(who) + ": no query points (N = 0)");
  for (Eigen::Index n = 0; n < queries_px.cols(); ++n) {
    const float x = queries_px(0, n), y = queries_px(1, n);
    if (!std::isfinite(x) || !std::isfinite(y) || x < 0 || y < 0 || x > size.width - 1 || y > size.height - 1)
      throw TrackingError(std::string(who) + ": query point " + std::to_string(n) + " (" + std::to_string(x) +
                          ", " + std::to_string(y) + ") lies outside the " + std::to_string(size.width) + "x" +
                          std::to_string(size.height) + " frame");
  }
}

inline bool inside(const cv::Point2f& p, const cv::Size& size) {
  return p.x >= 0 && p.y >= 0 && p.x <= size.width - 1 && p.y <= size.height - 1;
}

/// An image pyramid with derivatives, built once per frame and reused by every pass over it.
struct Pyramid {
  cv::Mat grey;
  std::vector<cv::Mat> levels;

  void build(const cv::Mat& frame, const LucasKanadeOptions& options) {
    if (frame.channels() == 3)
      cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
    else
      frame.copyTo(grey);
    cv::buildOpticalFlowPyramid(grey, levels, cv::Size(options.window_px, options.window_px), options.pyramid_levels);
  }
};

/// Whether the patch of `a` at `pa` and the patch of `b` at `pb` (grey images, sub-pixel centres)
/// show the same thing: correlated (robust to lighting) or nearly equal (for flat patches).
struct PatchMatch {
  cv::Mat patch_a, patch_b;

  bool operator()(const cv::Mat& a, const cv::Point2f& pa, const cv::Mat& b, const cv::Point2f& pb,
                  const LucasKanadeOptions& options, double min_correlation) {
    const cv::Size patch(options.patch_px, options.patch_px);
    cv::getRectSubPix(a, patch, pa, patch_a, CV_32F);
    cv::getRectSubPix(b, patch, pb, patch_b, CV_32F);
    return alike(patch_a, patch_b, options, min_correlation);
  }

  // The same test on two patches already cut out (CV_32F, same size, continuous).
  static bool alike(const cv::Mat& first, const cv::Mat& second, const LucasKanadeOptions& options,
                    double min_correlation) {
    const auto* a = first.ptr<float>();
    const auto* b = second.ptr<float>();
    const auto count = static_cast<int>(first.total());
    double sum_a = 0, sum_b = 0, sum_aa = 0, sum_bb = 0, sum_ab = 0, sum_abs = 0;
    for (int i = 0; i < count; ++i) {
      sum_a += a[i];
      sum_b += b[i];
      sum_aa += static_cast<double>(a[i]) * a[i];
      sum_bb += static_cast<double>(b[i]) * b[i];
      sum_ab += static_cast<double>(a[i]) * b[i];
      sum_abs += std::abs(a[i] - b[i]);
    }
    const double var_a = std::max(0.0, sum_aa / count - (sum_a / count) * (sum_a / count));
    if (var_a < options.flat_patch_std * options.flat_patch_std) return sum_abs / count <= options.max_patch_difference;
    const double var_b = std::max(0.0, sum_bb / count - (sum_b / count) * (sum_b / count));
    const double covariance = sum_ab / count - (sum_a / count) * (sum_b / count);
    return var_b > 0 && covariance >= min_correlation * std::sqrt(var_a * var_b);
  }
};

/// Buffers of one forward-backward pass, kept between frames so a pass does not reallocate them.
struct ForwardBackwardPass {
  std::vector<cv::Point2f> from, to, back;
  std::vector<unsigned char> status_forward, status_backward;
  std::vector<float> error;
  PatchMatch patch_match;

  // Tracks `from` (in `a`) to `to` (in `b`), starting from the initial guesses already in `to` when
  // use_initial_guess. ok(i): tracked both ways, back within the limit, inside the frame, and the
  // patches before and after correlated.
  void run(const Pyramid& a, const Pyramid& b, const LucasKanadeOptions& options, bool use_initial_guess,
           double min_correlation) {
    const cv::Size window(options.window_px, options.window_px);
    const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, options.max_iterations,
                                    options.epsilon_px);
    if (from.empty()) {
      to.clear();
      status_forward.clear();
      return;
    }
    const int flags = use_initial_guess ? cv::OPTFLOW_USE_INITIAL_FLOW : 0;
    cv::calcOpticalFlowPyrLK(a.levels, b.levels, from, to, status_forward, error, window, options.pyramid_levels,
                             criteria, flags, options.min_eigen_threshold);
    back = from;  // the start is the natural first guess for the way back
    cv::calcOpticalFlowPyrLK(b.levels, a.levels, to, back, status_backward, error, window, options.pyramid_levels,
                             criteria, cv::OPTFLOW_USE_INITIAL_FLOW, options.min_eigen_threshold);
    const float limit_sq = options.forward_backward_limit_px * options.forward_backward_limit_px;
    const cv::Size size = b.grey.size();
    for (std::size_t i = 0; i < from.size(); ++i) {
      const cv::Point2f d = back[i] - from[i];
      status_forward[i] = status_forward[i] != 0 && status_backward[i] != 0 && d.dot(d) <= limit_sq &&
                          inside(to[i], size) && std::isfinite(to[i].x) && std::isfinite(to[i].y);
      if (status_forward[i] && min_correlation > -1)
        status_forward[i] = patch_match(a.grey, from[i], b.grey, to[i], options, min_correlation);
    }
  }

  [[nodiscard]] bool ok(std::size_t i) const { return status_forward[i] != 0; }
};

}  // namespace internal

/// OpenCV pyramidal Lucas-Kanade with a forward-backward check (a PointTracker on cv::Mat frames,
/// 8-bit grey or BGR, all of the first frame's size).
class LucasKanadeTracker {
 public:
  using Frame = cv::Mat;

  /// Throws TrackingError naming the first option out of range.
  explicit LucasKanadeTracker(LucasKanadeOptions options = {}) : options_(options) { internal::check_options(options_); }

  /// Starts on the first frame from query points (pixels, 2 x N, inside the frame), all visible.
  void initialize(const cv::Mat& first_frame, const Eigen::Ref<const Eigen::Matrix2Xf>& queries_px) {
    internal::check_frame(first_frame, cv::Size(), "LucasKanadeTracker");
    internal::check_queries(queries_px, first_frame.size(), "LucasKanadeTracker");
    size_ = first_frame.size();
    positions_ = queries_px;
    visible_.setConstant(queries_px.cols(), true);
    previous_.build(first_frame, options_);
  }

  /// Tracks the visible points into the next frame; those failing the check become lost.
  void update(const cv::Mat& frame) {
    internal::check_frame(frame, size_, "LucasKanadeTracker");
    current_.build(frame, options_);
    pass_.from.clear();
    active_.clear();
    for (Eigen::Index n = 0; n < positions_.cols(); ++n) {
      if (!visible_(n)) continue;
      pass_.from.emplace_back(positions_(0, n), positions_(1, n));
      active_.push_back(static_cast<int>(n));
    }
    pass_.run(previous_, current_, options_, false, options_.min_patch_correlation);
    for (std::size_t i = 0; i < active_.size(); ++i) {
      const int n = active_[i];
      if (pass_.ok(i))
        positions_.col(n) << pass_.to[i].x, pass_.to[i].y;
      else
        visible_(n) = false;  // lost: keeps its last position
    }
    std::swap(previous_, current_);
  }

  [[nodiscard]] const Eigen::Matrix2Xf& positions() const { return positions_; }
  [[nodiscard]] const Visibility& visible() const { return visible_; }
  [[nodiscard]] int num_points() const { return static_cast<int>(positions_.cols()); }
  [[nodiscard]] const LucasKanadeOptions& options() const { return options_; }

 private:
  LucasKanadeOptions options_;
  cv::Size size_;
  Eigen::Matrix2Xf positions_;
  Visibility visible_;
  internal::Pyramid previous_, current_;
  internal::ForwardBackwardPass pass_;
  std::vector<int> active_;
};

static_assert(PointTracker<LucasKanadeTracker>);

}  // namespace hudor::tracking
