// The mask-guided tracker on a coloured synthetic object whose motion is known exactly: it follows
// the object while the hand covers most of it, where the rigid tracker alone stops.

#include <algorithm>
#include <cmath>
#include <vector>

#include <catch2/catch.hpp>
#include <opencv2/imgproc.hpp>

#include <hudor/tracking/mask_guided_tracker.hpp>
#include <hudor/tracking/rigid_tracker.hpp>

#include "synthetic_scene.hpp"

using namespace hudor::tracking;
using hudor::test::Box;
using hudor::test::Similarity2;
using hudor::test::WaveTexture;

namespace {

// A 120 x 80 object moving 3 px a frame to the right; from frame 6 to 24 a dark hand lies over
// its left half, moving with it (as a hand pushing it does), and its right half stays in view.
struct PushedObject {
  cv::Size size{320, 200};
  WaveTexture object{7}, background{11, 14, 0.35};
  Box box{40, 50, 160, 130};
  Box left_half{40, 50, 100, 130};
  [[nodiscard]] Similarity2 motion(int t) const {
    Similarity2 m;
    m.centre_px = {100, 90};
    m.translation_px = {3.0 * t, 0.0};
    return m;
  }
  [[nodiscard]] static bool covered(int t) { return t >= 6 && t <= 24; }
  [[nodiscard]] Box hand(int t) const {
    const double dx = 3.0 * t;
    return {box.x0 - 10 + dx, box.y0 - 10, left_half.x1 + 4 + dx, box.y1 + 10};
  }
  /// The frame in colour: the object blue (its texture in the blue channel), the rest grey.
  [[nodiscard]] cv::Mat frame(int t) const {
    return frame_at(motion(t), covered(t) ? std::vector<Box>{hand(t)} : std::vector<Box>{});
  }
  /// The object moved by m, behind the occluders.
  [[nodiscard]] cv::Mat frame_at(const Similarity2& m, const std::vector<Box>& occluders) const {
    const cv::Mat grey = hudor::test::render_object_scene(size, object, box, background, m, occluders);
    cv::Mat bgr(size, CV_8UC3);
    for (int y = 0; y < size.height; ++y)
      for (int x = 0; x < size.width; ++x) {
        const unsigned char v = grey.at<unsigned char>(y, x);
        bool hidden = false;
        for (const Box& o : occluders) hidden = hidden || o.contains(x, y);
        const Eigen::Vector2d u = m.inverse({x, y});
        const bool on_object = !hidden && box.contains(u.x(), u.y());
        bgr.at<cv::Vec3b>(y, x) = on_object ? cv::Vec3b(cv::saturate_cast<unsigned char>(60 + 0.8 * v), 30, 20) : cv::Vec3b(v, v, v);
      }
    return bgr;
  }
  [[nodiscard]] Eigen::Vector2f centre(int t, const Box& part) const {
    return motion(t).apply({0.5 * (part.x0 + part.x1), 0.5 * (part.y0 + part.y1)}).cast<float>();
  }
};

MaskGuidedOptions blue_options() {
  MaskGuidedOptions o;
  o.mask_hsv = parse_hsv_range("100,120,40:130,255,255");
  o.restart_grid = 60;
  return o;
}

}  // namespace

TEST_CASE("the mask-guided tracker reports what the rigid tracker reports until the rigid tracker loses the object",
          "[tracking][mask_guided]") {
  const PushedObject scene;
  const Eigen::Matrix2Xf queries = hudor::test::lattice_in(scene.box, 8, 8);
  RigidObjectTracker rigid;
  MaskGuidedTracker<> guided(blue_options());
  rigid.initialize(scene.frame(0), queries);
  guided.initialize(scene.frame(0), queries);
  for (int t = 1; t < 6; ++t) {
    const cv::Mat f = scene.frame(t);
    rigid.update(f);
    guided.update(f);
    CHECK(guided.positions() == rigid.positions());
    CHECK((guided.visible() == rigid.visible()).all());
  }
}

TEST_CASE("the mask-guided tracker follows an object the hand covers, where the rigid tracker stops", "[tracking][mask_guided]") {
  const PushedObject scene;
  // The query points lie on the object's left half (where the first frame's mask had them, say),
  // which the hand then hides: the rigid tracker loses every one of them.
  const Eigen::Matrix2Xf queries = hudor::test::lattice_in(scene.left_half, 8, 8);
  RigidObjectTracker rigid;
  MaskGuidedTracker<> guided(blue_options());
  rigid.initialize(scene.frame(0), queries);
  guided.initialize(scene.frame(0), queries);
  double worst_guided = 0, worst_rigid = 0, onset_guided = 0, drift_guided = 0;
  for (int t = 1; t <= 32; ++t) {
    const cv::Mat f = scene.frame(t);
    rigid.update(f);
    guided.update(f);
    const Eigen::Vector2f truth = scene.centre(t, scene.left_half);
    const double e_guided = (guided.positions().rowwise().mean() - truth).norm();
    const double e_rigid = (rigid.positions().rowwise().mean() - truth).norm();
    INFO("frame " << t << ": guided " << e_guided << " px, rigid " << e_rigid << " px");
    if (PushedObject::covered(t)) CHECK_FALSE(guided.visible()(0));  // the top-left point is under the hand
    if (t == 7) onset_guided = e_guided;
    if (t > 7) drift_guided = std::max(drift_guided, std::abs(e_guided - onset_guided));
    worst_guided = std::max(worst_guided, e_guided);
    worst_rigid = std::max(worst_rigid, e_rigid);
  }
  // Hidden from frame 6 to 24, the object moves 57 px: the rigid tracker's points stay behind.
  CHECK(worst_rigid > 30.0);
  // As the hand arrives (frames 6 and 7) the estimate misses up to two frames' motion (6 px); from
  // then on the tracker restarted on the right half carries the hidden points along with it.
  CHECK(worst_guided < 7.0);
  CHECK(drift_guided < 1.0);
  CHECK(guided.restarts() >= 1);
}

TEST_CASE("with no object colour in view the mask-guided tracker keeps the last estimates, none visible", "[tracking][mask_guided]") {
  const PushedObject scene;
  const Eigen::Matrix2Xf queries = hudor::test::lattice_in(scene.box, 8, 8);
  MaskGuidedTracker<> guided(blue_options());
  guided.initialize(scene.frame(0), queries);
  guided.update(scene.frame(1));
  const Eigen::Matrix2Xf before = guided.positions();
  const cv::Mat dark(scene.size, CV_8UC3, cv::Scalar(12, 12, 12));
  guided.update(dark);
  CHECK(guided.positions() == before);
  CHECK_FALSE(guided.visible().any());
}

TEST_CASE("an object that moves out of sight and lands in full view is found where it landed", "[tracking][mask_guided]") {
  // A card knocked off its box: the hand hides it, and it lands elsewhere within a frame. Every
  // point is lost; the mask, as large as in the first frame, shows where the whole object is now.
  const PushedObject scene;
  const Eigen::Matrix2Xf queries = hudor::test::lattice_in(scene.box, 8, 8);
  MaskGuidedTracker<> guided(blue_options());
  RigidObjectTracker rigid;
  Similarity2 m;
  m.centre_px = {100, 90};
  guided.initialize(scene.frame_at(m, {}), queries);
  rigid.initialize(scene.frame_at(m, {}), queries);
  const Eigen::Vector2f start = guided.positions().rowwise().mean();
  const Box hand{20, 30, 180, 150};  // over the whole object
  guided.update(scene.frame_at(m, {hand}));
  rigid.update(scene.frame_at(m, {hand}));
  m.translation_px = {110.0, 45.0};  // far beyond a frame's capture range
  for (int t = 0; t < 3; ++t) {
    const cv::Mat f = scene.frame_at(m, {});
    guided.update(f);
    rigid.update(f);
  }
  const Eigen::Vector2f truth = start + Eigen::Vector2f(110.0f, 45.0f);
  INFO("guided at " << guided.positions().rowwise().mean().transpose() << ", rigid at " << rigid.positions().rowwise().mean().transpose()
                    << ", truth " << truth.transpose());
  CHECK((rigid.positions().rowwise().mean() - truth).norm() > 50.0);  // the inner tracker alone stays behind
  CHECK((guided.positions().rowwise().mean() - truth).norm() < 2.0);
  CHECK(guided.restarts() >= 1);
  // Followed again from there: the next small motion is tracked.
  m.translation_px = {113.0, 45.0};
  guided.update(scene.frame_at(m, {}));
  CHECK((guided.positions().rowwise().mean() - (truth + Eigen::Vector2f(3.0f, 0.0f))).norm() < 1.0);
}

TEST_CASE("mask-guided tracker options out of range are refused, naming the field", "[tracking][mask_guided][errors]") {
  MaskGuidedOptions o = blue_options();
  o.min_visible_fraction = 1.5;
  CHECK_THROWS_WITH(MaskGuidedTracker<>(o), Catch::Contains("min_visible_fraction"));
  o = blue_options();
  o.min_points = 1;
  CHECK_THROWS_WITH(MaskGuidedTracker<>(o), Catch::Contains("min_points"));
  o = blue_options();
  o.same_view_area_ratio = 0.9;  // a band that holds nothing, not even the first frame's mask
  CHECK_THROWS_WITH(MaskGuidedTracker<>(o), Catch::Contains("same_view_area_ratio"));
}
