// Alignment of the fingertip stream with the camera frames, on synthetic streams with known answers.

#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include "hudor/retarget/alignment.hpp"
#include "retarget_test_data.hpp"

using namespace hudor;
using hudor::test::require_error_with;

namespace {

// A 60 Hz stream from t0 whose coordinates are affine in time: x = a + b t, so linear interpolation
// is exact and the answer at any time is known.
retarget::FingertipStream affine_stream(double t0, int samples) {
  retarget::FingertipStream s;
  s.position_m.resize(12, samples);
  for (int k = 0; k < samples; ++k) {
    const double t = t0 + k / 60.0;
    s.time_s.push_back(t);
    for (int r = 0; r < 12; ++r) s.position_m(r, k) = 0.01 * r + (0.5 - 0.1 * r) * (t - t0);
  }
  return s;
}

double affine_value(int r, double t, double t0) { return 0.01 * r + (0.5 - 0.1 * r) * (t - t0); }

std::vector<double> frames_at(double t0, double rate_hz, int count) {
  std::vector<double> t;
  for (int k = 0; k < count; ++k) t.push_back(t0 + k / rate_hz);
  return t;
}

}  // namespace

TEST_CASE("linear interpolation of an affine stream is exact at every frame time", "[retarget][alignment]") {
  const double t0 = 50.0;
  const auto stream = affine_stream(t0, 600);                // 10 s
  const auto frames = frames_at(t0 + 0.0123, 30.0, 290);     // a 30 Hz camera, offset from the samples
  const retarget::PinchEvents pinch{t0 + 1.0, t0 + 8.0};
  const auto aligned = retarget::align_demonstration(stream, frames, pinch);
  REQUIRE(aligned.size() > 30);
  for (int k = 0; k < aligned.size(); ++k)
    for (int r = 0; r < 12; ++r) CHECK(aligned.fingertip_m(r, k) == Approx(affine_value(r, aligned.time_s[k], t0)).margin(1e-12));
}

TEST_CASE("nearest sampling returns the nearest sample's values", "[retarget][alignment]") {
  const double t0 = 0.0;
  const auto stream = affine_stream(t0, 600);
  const auto frames = frames_at(0.004, 25.0, 240);
  retarget::AlignmentOptions options;
  options.interpolation = retarget::Interpolation::nearest;
  const auto aligned = retarget::align_demonstration(stream, frames, {0.5, 9.0}, options);
  for (int k = 0; k < aligned.size(); ++k) {
    const double nearest_sample_time = std::round(aligned.time_s[k] * 60.0) / 60.0;
    for (int r = 0; r < 12; ++r) CHECK(aligned.fingertip_m(r, k) == Approx(affine_value(r, nearest_sample_time, t0)).margin(1e-12));
  }
}

TEST_CASE("steps take the first camera frame at or after each 5 Hz reference time", "[retarget][alignment]") {
  const auto stream = affine_stream(0.0, 600);
  const auto frames = frames_at(0.01, 30.0, 290);
  const retarget::PinchEvents pinch{1.003, 4.0};  // snapped to the sample at 1.0 s and 4.0 s
  const auto aligned = retarget::align_demonstration(stream, frames, pinch);
  CHECK(aligned.start_s == Approx(1.0).margin(1e-12));
  CHECK(aligned.end_s == Approx(4.0).margin(1e-12));
  // Reference times 1.0, 1.2, ..., 4.0 (16 of them); frame k is at 0.01 + k / 30, so the first
  // frame >= 1.0 + 0.2 j is k = ceil((0.99 + 0.2 j) * 30) = 30 + 6 j; 3.8 -> frame 114 (3.81 s)
  // and 4.0 has no frame before the end (4.01 > 4.0).
  REQUIRE(aligned.size() == 15);
  for (int j = 0; j < 15; ++j) {
    CHECK(aligned.frame_index[j] == 30 + 6 * j);
    CHECK(aligned.time_s[j] == frames[30 + 6 * j]);
  }
}

TEST_CASE("the step rate is a parameter", "[retarget][alignment]") {
  const auto stream = affine_stream(0.0, 600);
  const auto frames = frames_at(0.0, 30.0, 290);
  retarget::AlignmentOptions options;
  options.rate_hz = 10.0;
  const auto aligned = retarget::align_demonstration(stream, frames, {1.0, 2.0}, options);
  REQUIRE(aligned.size() == 11);  // 1.0, 1.1, ..., 2.0 s, each a frame exactly
  for (int j = 0; j < aligned.size(); ++j) CHECK(aligned.time_s[j] == Approx(1.0 + 0.1 * j).margin(1e-9));
}

TEST_CASE("wrist rotations are interpolated on the sphere", "[retarget][alignment]") {
  retarget::FingertipStream s = affine_stream(0.0, 3);
  const Eigen::Vector3d axis = Eigen::Vector3d(0.2, -1, 0.4).normalized();
  for (int k = 0; k < 3; ++k) {
    Eigen::Isometry3d H = Eigen::Isometry3d::Identity();
    H.linear() = Eigen::AngleAxisd(0.6 * k, axis).toRotationMatrix();
    H.translation() = Eigen::Vector3d(k, 0, 0);
    s.wrist_pose.push_back(H);
  }
  Eigen::Matrix<double, 12, 1> tips = Eigen::Matrix<double, 12, 1>::Zero();
  Eigen::Isometry3d wrist;
  retarget::sample_fingertips(s, 0.25 / 60.0, retarget::Interpolation::linear, tips, &wrist);
  CHECK(Eigen::AngleAxisd(wrist.rotation().transpose() * Eigen::AngleAxisd(0.15, axis).toRotationMatrix()).angle() < 1e-12);
  CHECK((wrist.translation() - Eigen::Vector3d(0.25, 0, 0)).norm() < 1e-12);
}

TEST_CASE("a fingertip gap longer than the bound is an error naming the time and the gap", "[retarget][alignment][bad_input]") {
  auto stream = affine_stream(0.0, 600);
  // Remove samples 180..210 (3.0 s to 3.5 s): a gap of 0.5333 s after the sample at 2.9833 s.
  std::vector<double> t;
  Eigen::Matrix<double, 12, Eigen::Dynamic> p(12, 0);
  std::vector<int> kept;
  for (int k = 0; k < 600; ++k)
    if (k < 180 || k > 210) kept.push_back(k);
  p.resize(12, static_cast<Eigen::Index>(kept.size()));
  for (std::size_t i = 0; i < kept.size(); ++i) {
    t.push_back(stream.time_s[kept[i]]);
    p.col(static_cast<Eigen::Index>(i)) = stream.position_m.col(kept[i]);
  }
  stream.time_s = t;
  stream.position_m = p;
  const auto frames = frames_at(0.0, 30.0, 290);
  require_error_with([&] { (void)retarget::align_demonstration(stream, frames, {1.0, 8.0}); },
                     {"fingertip gap of 0.5333", "at 2.9833", "max_fingertip_gap_s"});
  // Outside the pinch window the same gap does not matter.
  CHECK(retarget::align_demonstration(stream, frames, {4.0, 8.0}).size() > 0);
}

TEST_CASE("a camera frame gap longer than the bound is an error naming the time and the gap", "[retarget][alignment][bad_input]") {
  const auto stream = affine_stream(0.0, 600);
  std::vector<double> frames = frames_at(0.0, 30.0, 60);       // up to 1.9667 s
  for (double t : frames_at(3.0, 30.0, 150)) frames.push_back(t);  // then from 3.0 s
  require_error_with([&] { (void)retarget::align_demonstration(stream, frames, {1.0, 8.0}); },
                     {"camera frame gap of 1.0333", "at 1.9666", "frame 60 at 3 s", "max_frame_gap_s"});
}

TEST_CASE("a step rate above the camera's rate is an error", "[retarget][alignment][bad_input]") {
  const auto stream = affine_stream(0.0, 600);
  const auto frames = frames_at(0.0, 4.0, 40);
  require_error_with([&] { (void)retarget::align_demonstration(stream, frames, {1.0, 8.0}); }, {"rate_hz = 5", "twice", "slower"});
}

TEST_CASE("bad alignment options are named", "[retarget][alignment][bad_input]") {
  const auto stream = affine_stream(0.0, 600);
  const auto frames = frames_at(0.0, 30.0, 290);
  retarget::AlignmentOptions options;
  options.rate_hz = 0.0;
  require_error_with([&] { (void)retarget::align_demonstration(stream, frames, {1.0, 8.0}, options); }, {"rate_hz = 0", "positive"});
  options = {};
  options.max_fingertip_gap_s = -1.0;
  require_error_with([&] { (void)retarget::align_demonstration(stream, frames, {1.0, 8.0}, options); }, {"max_fingertip_gap_s = -1"});
}

TEST_CASE("a loaded demonstration aligns on its own streams", "[retarget][alignment]") {
  const auto demo = test::make_demonstration(300);
  const auto aligned = retarget::align_demonstration(demo);
  REQUIRE(aligned.size() > 0);
  CHECK(aligned.wrist_pose.size() == static_cast<std::size_t>(aligned.size()));
  CHECK(aligned.time_s.front() >= aligned.start_s);
  CHECK(aligned.time_s.back() <= aligned.end_s);
  for (int k = 1; k < aligned.size(); ++k) CHECK(aligned.time_s[k] - aligned.time_s[k - 1] == Approx(0.2).margin(1.0 / 30.0));
}
