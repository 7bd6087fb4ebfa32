#pragma once
// A point tracker that keeps following an object the hand covers: an inner point tracker
// (RigidObjectTracker by default) follows the object's points while enough of them are visible;
// when the hand hides most of them, the tracker starts again on the part of the object its colour
// mask (the first frame's prompt) still shows, and the object moves with that part.
//
// The object's N points (what positions() reports, the query points' estimates) move with the
// inner tracker's points since it last started:
//  - an inner point counts as followed while the inner tracker sees it and it lies on the object's
//    colour (the mask with its texture's holes closed): a point the moving hand carried off onto
//    itself is not the object's;
//  - while the inner tracker follows at least min_points points and min_visible_fraction of its
//    points, E_t = S_t(E_start), S_t the motion (RANSAC similarity; a translation when the inner
//    points span less than min_spread_px) from where the inner points started to where they are
//    now, fitted to its visible points. Visibility is the inner tracker's while it runs on the
//    query points themselves, and "inside the object's colour mask" once it has restarted;
//  - when it follows fewer, the points hold this frame (the few it still follows are mostly at the
//    hand's edge, dragged along by it; with none followed, they move with the colour mask's
//    centroid when the mask kept its area within 25 %), every point becomes invisible (an
//    estimate), and the inner tracker restarts on a grid of the visible mask's interior, if that
//    grid has min_points points;
//  - when the inner tracker has lost the object but its colour mask is about as large as in the
//    first frame (within 20 % below, 25 % above), the whole object is in view again: the points
//    move so that their centroid sits where it sat on the first frame's mask (a translation; a
//    card that fell off its box faster than the inner tracker's capture range is found where it
//    landed, instead of held where it was last followed), and the inner tracker restarts there;
//  - with nothing of the object in view, the points keep their last estimate, invisible.
// While every point the inner tracker sees lies on the object's colour and it has not restarted,
// it reports exactly what the inner tracker reports.

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <hudor/tracking/mask.hpp>
#include <hudor/tracking/point_tracker.hpp>
#include <hudor/tracking/query_points.hpp>
#include <hudor/tracking/rigid_tracker.hpp>

namespace hudor::tracking {

struct MaskGuidedOptions {
  HsvRange mask_hsv;              ///< the object's colour (the first frame's mask prompt)
  int min_points = 8;             ///< fewest followed inner points for the inner tracker's estimate
  /// Fewest followed inner points as a share of its points: below it the inner tracker's motion,
  /// fitted to a small patch of the object (often a strip along the hand's edge), is not trusted.
  double min_visible_fraction = 1.0 / 3.0;
  int min_mask_pixels = 30;       ///< fewest mask pixels for the mask to say where the object is
  double min_spread_px = 6.0;     ///< thinner inner point sets give a translation, not a similarity
  int restart_grid = k_default_grid_size;  ///< query grid of a restart (grid_query_points)
  /// A restart's points lie at least this far inside the visible mask (its texture's holes
  /// closed): points at the hand's edge are dragged along by the moving hand.
  int edge_margin_px = 5;
  double ransac_threshold_px = 2.0;
  /// A mask whose pixel count is within this factor of another's (here 0.8-1.25 x) shows the same
  /// view of the object: as large as the first frame's, the whole object is in view again.
  double same_view_area_ratio = 1.25;
  /// The colour mask through HsvLookup's table and the closing near the mask's pixels only
  /// (close_near): the same masks, cheaper. false: hsv_in_range and cv::morphologyEx over the
  /// whole frame, every frame (the reference they are tested against; the episode benchmark's
  /// "before").
  bool colour_table = true;
};

template <PointTracker Inner = RigidObjectTracker>
  requires std::same_as<typename Inner::Frame, cv::Mat>
class MaskGuidedTracker {
 public:
  using Frame = cv::Mat;

  explicit MaskGuidedTracker(MaskGuidedOptions options = {}, Inner inner = Inner{})
      : options_(std::move(options)), inner_(std::move(inner)) {
    const auto bad = [](const std::string& field, double value) {
      throw TrackingError("MaskGuidedOptions: field '" + field + "' = " + std::to_string(value) + " is out of range");
    };
    if (options_.min_points < 2) bad("min_points", options_.min_points);
    if (options_.min_mask_pixels < 1) bad("min_mask_pixels", options_.min_mask_pixels);
    if (!(options_.min_spread_px >= 0)) bad("min_spread_px", options_.min_spread_px);
    if (!(options_.min_visible_fraction >= 0 && options_.min_visible_fraction <= 1)) bad("min_visible_fraction", options_.min_visible_fraction);
    if (options_.restart_grid < 2) bad("restart_grid", options_.restart_grid);
    if (options_.edge_margin_px < 0) bad("edge_margin_px", options_.edge_margin_px);
    if (!(options_.ransac_threshold_px > 0)) bad("ransac_threshold_px", options_.ransac_threshold_px);
    if (!(options_.same_view_area_ratio >= 1)) bad("same_view_area_ratio", options_.same_view_area_ratio);
    disc_ = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * options_.edge_margin_px + 1, 2 * options_.edge_margin_px + 1));
    if (options_.colour_table) colour_ = HsvLookup::shared(options_.mask_hsv);
  }

  void initialize(const cv::Mat& first_frame, const Eigen::Ref<const Eigen::Matrix2Xf>& queries_px) {
    inner_.initialize(first_frame, queries_px);
    positions_ = queries_px;
    start_positions_ = queries_px;
    inner_start_ = queries_px;
    visible_.setConstant(queries_px.cols(), true);
    on_queries_ = true;
    colour_mask(first_frame);
    mask_summary_ = mask_centroid(mask_);
    first_mask_pixels_ = mask_summary_.pixels;
    remember_mask(first_mask_pixels_);
    // Where the points' centroid sits on the unoccluded object's mask.
    first_offset_ = mask_known_ ? Eigen::Vector2f(queries_px.rowwise().mean() - last_centroid_) : Eigen::Vector2f::Zero();
    restarts_ = 0;
  }

  void update(const cv::Mat& frame) {
    inner_.update(frame);
    colour_mask(frame);
    mask_summary_ = mask_centroid(mask_);
    const int mask_pixels = mask_summary_.pixels;
    if (colour_) close_near(mask_, mask_summary_.bounds, disc_, closed_);
    else cv::morphologyEx(mask_, closed_, cv::MORPH_CLOSE, disc_);
    // The inner points it follows on the object's colour: a point the hand carried off onto
    // itself is not the object's.
    const Visibility& inner_visible = inner_.visible();
    on_object_ = inner_visible;
    for (Eigen::Index n = 0; n < on_object_.size(); ++n)
      if (on_object_(n) && !in_mask(closed_, inner_.positions().col(n))) on_object_(n) = false;
    const int followed = static_cast<int>(on_object_.count());
    const double needed = std::max<double>(options_.min_points, options_.min_visible_fraction * static_cast<double>(inner_visible.size()));
    if (followed >= needed) {
      if (on_queries_ && followed == static_cast<int>(inner_visible.count())) {
        positions_ = inner_.positions();
        visible_ = inner_visible;
        remember_mask(mask_pixels);
        return;
      }
      if (fit_inner_motion()) {
        apply_motion();
        mark_visible_in_mask();
        remember_mask(mask_pixels);
        return;
      }
    }
    // The hand hides most of the inner points: the object moves with what is still seen of it.
    visible_.setConstant(false);
    // The few inner points still followed are not trusted (they are mostly at the hand's edge,
    // dragged along by it): the object holds this frame unless nothing is followed and its mask,
    // about as large as before, moved in view.
    Eigen::Vector2f shift = Eigen::Vector2f::Zero();
    const bool mask_seen = mask_pixels >= options_.min_mask_pixels;
    if (mask_seen && first_mask_pixels_ >= options_.min_mask_pixels && about_as_large(mask_pixels, first_mask_pixels_))
      shift = centroid() + first_offset_ - positions_.rowwise().mean();  // the whole object in view
    else if (followed == 0 && mask_seen && mask_known_ && about_as_large(mask_pixels, last_mask_pixels_))
      shift = centroid() - last_centroid_;
    positions_.colwise() += shift;
    remember_mask(mask_pixels);
    if (mask_pixels < options_.min_mask_pixels) return;
    // The restart's points: on the visible mask with its texture's holes closed, at least
    // edge_margin_px inside it.
    cv::erode(closed_, interior_, disc_);
    const Eigen::Matrix2Xf queries = lattice_points_on_mask(interior_, options_.restart_grid);
    if (queries.cols() < options_.min_points) return;
    inner_.initialize(frame, queries);
    inner_start_ = queries;
    start_positions_ = positions_;
    on_queries_ = false;
    ++restarts_;
  }

  [[nodiscard]] const Eigen::Matrix2Xf& positions() const { return positions_; }
  [[nodiscard]] const Visibility& visible() const { return visible_; }
  [[nodiscard]] int num_points() const { return static_cast<int>(positions_.cols()); }
  /// How often the inner tracker restarted on the visible mask.
  [[nodiscard]] int restarts() const { return restarts_; }
  [[nodiscard]] const Inner& inner() const { return inner_; }

 private:
  // The current mask's centroid; only called on a mask of at least min_mask_pixels (>= 1) pixels.
  [[nodiscard]] Eigen::Vector2f centroid() const { return mask_summary_.centroid_px.value().cast<float>(); }
  void colour_mask(const cv::Mat& frame) {
    if (colour_) colour_->mask(frame, mask_);
    else mask_ = hsv_in_range(frame, options_.mask_hsv);
  }

  // A mask of `pixels` pixels against one of `reference` pixels: the same view of the object.
  [[nodiscard]] bool about_as_large(int pixels, int reference) const {
    return pixels >= (1.0 / options_.same_view_area_ratio) * reference && pixels <= options_.same_view_area_ratio * reference;
  }

  void remember_mask(int pixels) {
    mask_known_ = pixels >= options_.min_mask_pixels;
    last_mask_pixels_ = pixels;
    if (mask_known_) last_centroid_ = centroid();
  }

  // The motion from the inner points' start to their visible positions now: a similarity, or a
  // translation when the visible start points lie within a thin strip (a similarity's rotation
  // and scale are not determined there).
  bool fit_inner_motion() {
    src_.clear();
    dst_.clear();
    const Eigen::Matrix2Xf& now = inner_.positions();
    for (Eigen::Index n = 0; n < now.cols(); ++n) {
      if (!on_object_(n)) continue;
      src_.emplace_back(inner_start_(0, n), inner_start_(1, n));
      dst_.emplace_back(now(0, n), now(1, n));
    }
    if (static_cast<int>(src_.size()) < options_.min_points) return false;
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const cv::Point2f& p : src_) mean += Eigen::Vector2d(p.x, p.y);
    mean /= static_cast<double>(src_.size());
    Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();
    for (const cv::Point2f& p : src_) {
      const Eigen::Vector2d d = Eigen::Vector2d(p.x, p.y) - mean;
      covariance += d * d.transpose() / static_cast<double>(src_.size());
    }
    const double half_trace = 0.5 * (covariance(0, 0) + covariance(1, 1));
    const double radius = std::hypot(0.5 * (covariance(0, 0) - covariance(1, 1)), covariance(0, 1));
    if (std::sqrt(std::max(0.0, half_trace - radius)) < options_.min_spread_px) {  // the smaller principal spread
      std::vector<float> dx, dy;
      for (std::size_t i = 0; i < src_.size(); ++i) {
        dx.push_back(dst_[i].x - src_[i].x);
        dy.push_back(dst_[i].y - src_[i].y);
      }
      std::nth_element(dx.begin(), dx.begin() + static_cast<long>(dx.size() / 2), dx.end());
      std::nth_element(dy.begin(), dy.begin() + static_cast<long>(dy.size() / 2), dy.end());
      motion_ << 1, 0, dx[dx.size() / 2], 0, 1, dy[dy.size() / 2];
      return true;
    }
    const cv::Mat model = cv::estimateAffinePartial2D(src_, dst_, cv::noArray(), cv::RANSAC, options_.ransac_threshold_px);
    if (model.empty()) return false;
    for (int r = 0; r < 2; ++r)
      for (int c = 0; c < 3; ++c) motion_(r, c) = static_cast<float>(model.at<double>(r, c));
    return motion_.allFinite();
  }
  void apply_motion() { positions_ = (motion_.leftCols<2>() * start_positions_).colwise() + motion_.col(2); }
  static bool in_mask(const cv::Mat& mask, const Eigen::Ref<const Eigen::Vector2f>& p) {
    const int x = static_cast<int>(std::lround(p.x())), y = static_cast<int>(std::lround(p.y()));
    return x >= 0 && y >= 0 && x < mask.cols && y < mask.rows && mask.at<std::uint8_t>(y, x) != 0;
  }
  void mark_visible_in_mask() {
    for (Eigen::Index n = 0; n < positions_.cols(); ++n) visible_(n) = in_mask(mask_, positions_.col(n));
  }

  MaskGuidedOptions options_;
  Inner inner_;
  Eigen::Matrix2Xf positions_, start_positions_, inner_start_;
  Visibility visible_;
  bool on_queries_ = true;  // the inner tracker still runs on the query points themselves
  cv::Mat disc_;  // the structuring element of the edge margin
  std::shared_ptr<const HsvLookup> colour_;  // hsv_in_range of options_.mask_hsv; null without colour_table
  cv::Mat mask_, closed_, interior_;
  MaskCentroid mask_summary_;  // of mask_
  Visibility on_object_;
  int last_mask_pixels_ = 0;
  int first_mask_pixels_ = 0;
  Eigen::Vector2f first_offset_ = Eigen::Vector2f::Zero();
  bool mask_known_ = false;
  Eigen::Vector2f last_centroid_ = Eigen::Vector2f::Zero();
  Eigen::Matrix<float, 2, 3> motion_ = Eigen::Matrix<float, 2, 3>::Zero();
  std::vector<cv::Point2f> src_, dst_;
  int restarts_ = 0;
};

static_assert(PointTracker<MaskGuidedTracker<>>);

}  // namespace hudor::tracking
