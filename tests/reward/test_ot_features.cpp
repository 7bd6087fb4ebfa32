// The OT baselines (Image-OT against POT, Point-OT against analytic answers) and the encoders.

#include <catch2/catch.hpp>

#include <random>
#include <string>
#include <vector>

#include "hudor/reward/features.hpp"
#include "hudor/reward/ot_rewards.hpp"
#include "reward_fixtures.hpp"

using hudor::reward::Image;
using hudor::tracking::PointTracksd;

namespace {

Eigen::MatrixXd load(const std::string& name) { return hudor::test::load_reward_fixture(name); }

// N points spread over a 64 x 64 px square at (200, 150), moved by shift(t) in frame t.
template <class Shift>
PointTracksd square_tracks(int frames, int points, Shift shift) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 64.0);
  Eigen::Matrix2Xd object(2, points);
  for (int n = 0; n < points; ++n) object.col(n) << 200.0 + u(rng), 150.0 + u(rng);
  PointTracksd tracks(frames, points);
  for (int t = 0; t < frames; ++t) tracks.frame(t) = object.colwise() + shift(t);
  return tracks;
}

Image gray_image(const Eigen::ArrayXXf& values) {
  Image image;
  image.pixels = values;
  return image;
}

}  // namespace

TEST_CASE("Image-OT rewards equal FISH's -diag(P C^T) computed with POT") {
  const Eigen::VectorXd rewards = hudor::reward::image_ot_rewards(load("fish_X.npy"), load("fish_Y.npy"));
  const Eigen::VectorXd expected = load("fish_rewards.npy");
  REQUIRE(rewards.size() == 20);
  CHECK((rewards - expected).cwiseAbs().maxCoeff() < 1e-12);
}

TEST_CASE("Point-OT of a point set against itself costs almost nothing, a shifted copy its squared shift") {
  const auto human = square_tracks(4, 50, [](int) { return Eigen::Vector2d(0, 0); });
  const auto robot = square_tracks(4, 50, [](int t) { return Eigen::Vector2d(6.4 * t, 0.0); });
  hudor::reward::PointOtOptions options;
  options.normalisation = {64.0, 64.0};  // the square is 1 x 1 in normalised units
  options.sinkhorn.epsilon = 1e-3;
  options.sinkhorn.max_iterations = 2000;
  const Eigen::VectorXd same = hudor::reward::point_ot_rewards(human, human, options);
  CHECK(same.cwiseAbs().maxCoeff() < 5e-3);
  const Eigen::VectorXd shifted = hudor::reward::point_ot_rewards(human, robot, options);
  for (int t = 1; t < 4; ++t) CHECK(shifted(t) == Approx(-0.01 * t * t).epsilon(0.15));
}

TEST_CASE("Point-OT without use_occluded_estimates ignores hidden points") {
  auto human = square_tracks(3, 30, [](int) { return Eigen::Vector2d(0, 0); });
  auto robot = square_tracks(3, 30, [](int t) { return Eigen::Vector2d(3.0 * t, 1.0); });
  hudor::reward::PointOtOptions options;
  options.points.use_occluded_estimates = false;
  const Eigen::VectorXd clean = hudor::reward::point_ot_rewards(human, robot, options);
  // Stale far-away positions of hidden points must not count: the same as dropping those points.
  PointTracksd robot_fewer(3, 29);
  for (int t = 0; t < 3; ++t) robot_fewer.frame(t) = robot.frame(t).rightCols(29);
  robot.point(1, 0) << 5000.0, 5000.0;
  robot.visible(1, 0) = false;
  const Eigen::VectorXd hidden = hudor::reward::point_ot_rewards(human, robot, options);
  CHECK(hidden(0) == Approx(clean(0)));
  CHECK(hidden(1) == Approx(hudor::reward::point_ot_rewards(human, robot_fewer, options)(1)).epsilon(1e-9));
  for (int n = 0; n < 30; ++n) robot.visible(2, n) = n < 2;
  CHECK_THROWS_WITH(hudor::reward::point_ot_rewards(human, robot, options),
                    Catch::Contains("'visible'") && Catch::Contains("frame 2 has 2"));
}

TEST_CASE("Point-OT with use_occluded_estimates (the default) scores hidden points at their positions, as if visible") {
  auto human = square_tracks(3, 30, [](int) { return Eigen::Vector2d(0, 0); });
  auto robot = square_tracks(3, 30, [](int t) { return Eigen::Vector2d(3.0 * t, 1.0); });
  hudor::reward::PointOtOptions options;
  CHECK(options.points.use_occluded_estimates);
  const Eigen::VectorXd visible = hudor::reward::point_ot_rewards(human, robot, options);
  for (int n = 0; n < 30; ++n) robot.visible(2, n) = n < 2;  // too few to score without the option
  human.visible(1, 5) = false;
  const Eigen::VectorXd estimates = hudor::reward::point_ot_rewards(human, robot, options);
  CHECK((estimates - visible).cwiseAbs().maxCoeff() < 1e-12);
}

TEST_CASE("area resizing averages the pixels each output pixel covers") {
  Eigen::ArrayXXf in(4, 6);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 6; ++x) in(y, x) = static_cast<float>(10 * y + x);
  const Eigen::ArrayXXf out = hudor::reward::area_resize(in, 2, 3);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 3; ++x) CHECK(out(y, x) == Approx(in.block(2 * y, 2 * x, 2, 2).mean()));
  const Eigen::ArrayXXf third = hudor::reward::area_resize(in.row(0), 1, 4);  // 1.5 input pixels each
  CHECK(third(0, 0) == Approx((0.0 + 0.5 * 1.0) / 1.5));
}

TEST_CASE("the thumbnail encoder returns the unit-normalised thumbnail, RGB and BGR alike") {
  Image rgb;
  rgb.channels = 3;
  rgb.pixels.resize(2, 6);
  rgb.pixels << 1, 0, 0, 0, 1, 0,  //
      0, 0, 1, 1, 1, 1;
  Image bgr = rgb;
  bgr.order = hudor::reward::ChannelOrder::bgr;
  for (int x = 0; x < 2; ++x)
    for (int y = 0; y < 2; ++y) std::swap(bgr.pixels(y, 3 * x), bgr.pixels(y, 3 * x + 2));
  const hudor::reward::DownsampledGrayEncoder encoder{2, 2};
  Eigen::VectorXf f_rgb, f_bgr;
  encoder.extract(rgb, f_rgb);
  encoder.extract(bgr, f_bgr);
  Eigen::Vector4f luma(0.299f, 0.587f, 0.114f, 1.0f);
  CHECK((f_rgb - luma.normalized()).cwiseAbs().maxCoeff() < 1e-6f);
  CHECK((f_bgr - f_rgb).cwiseAbs().maxCoeff() < 1e-6f);
}

TEST_CASE("HOG puts a horizontal edge's gradient in the 90 degree bin and a vertical edge's around 0") {
  Eigen::ArrayXXf horizontal(64, 64), vertical(64, 64);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      horizontal(y, x) = static_cast<float>(y * y);
      vertical(y, x) = static_cast<float>(x * x);
    }
  const hudor::reward::HogEncoder hog;
  Eigen::VectorXf f;
  hog.extract(gray_image(horizontal), f);
  REQUIRE(f.size() == 1764);
  REQUIRE(f.size() == hog.feature_size(gray_image(horizontal)));
  Eigen::VectorXf per_bin = Eigen::VectorXf::Zero(9);
  for (Eigen::Index i = 0; i < f.size(); ++i) per_bin(i % 9) += f(i);
  CHECK(per_bin(4) == Approx(per_bin.sum()));  // bin 4 is centred on 90 degrees
  hog.extract(gray_image(vertical), f);
  per_bin.setZero();
  for (Eigen::Index i = 0; i < f.size(); ++i) per_bin(i % 9) += f(i);
  CHECK(per_bin(0) == Approx(per_bin(8)));  // 0 degrees lies halfway between the centres 10 and 170
  CHECK(per_bin(0) + per_bin(8) == Approx(per_bin.sum()));
}

TEST_CASE("Image-OT over encoded frames prefers the matching frame") {
  // Frames of a bright square sliding right; the robot's sequence is the human's, reversed.
  std::vector<Image> human, robot;
  for (int t = 0; t < 6; ++t) {
    Eigen::ArrayXXf f = Eigen::ArrayXXf::Constant(32, 32, 0.1f);
    f.block(10, 2 + 4 * t, 8, 8) = 1.0f;
    human.push_back(gray_image(f));
  }
  robot.assign(human.rbegin(), human.rend());
  const hudor::reward::DownsampledGrayEncoder encoder{8, 8};
  const Eigen::MatrixXf h = hudor::reward::encode_frames(encoder, human);
  const Eigen::VectorXf same = hudor::reward::image_ot_rewards(h, h);
  const Eigen::VectorXf reversed = hudor::reward::image_ot_rewards(hudor::reward::encode_frames(encoder, robot), h);
  CHECK(same.sum() > reversed.sum() - 1e-6f);  // any permutation costs at least as much as the identity
  CHECK(same.cwiseAbs().maxCoeff() < 0.05f);
}

TEST_CASE("bad images and encoders are refused naming the field") {
  Image bad;
  bad.channels = 2;
  bad.pixels.resize(3, 4);
  CHECK_THROWS_WITH(hudor::reward::check_image(bad), Catch::Contains("'channels'"));
  bad.channels = 3;
  CHECK_THROWS_WITH(hudor::reward::check_image(bad), Catch::Contains("'pixels'"));
  Eigen::VectorXf f;
  CHECK_THROWS_WITH((hudor::reward::HogEncoder{8, 8, 9}.extract(gray_image(Eigen::ArrayXXf::Ones(8, 8)), f)),
                    Catch::Contains("'size'"));
  const std::vector<Image> black(2, gray_image(Eigen::ArrayXXf::Zero(4, 4)));
  const Eigen::MatrixXf zero = hudor::reward::encode_frames(hudor::reward::DownsampledGrayEncoder{}, black);
  CHECK_THROWS_WITH(hudor::reward::image_ot_rewards(zero, zero), Catch::Contains("robot features") &&
                                                                    Catch::Contains("norm 0"));
}

TEST_CASE("Point-OT on the last k frames scores only them, each as the dense reward does") {
  const auto human = square_tracks(6, 40, [](int) { return Eigen::Vector2d(0, 0); });
  const auto robot = square_tracks(6, 40, [](int t) { return Eigen::Vector2d(6.4 * t, 0.0); });
  hudor::reward::PointOtOptions options;
  options.normalisation = {64.0, 64.0};
  const Eigen::VectorXd dense = hudor::reward::point_ot_rewards(human, robot, options);
  options.last_frames = 2;
  const Eigen::VectorXd last = hudor::reward::point_ot_rewards(human, robot, options);
  REQUIRE(last.size() == 6);
  CHECK(last.head(4).isZero());
  CHECK(last.tail(2) == dense.tail(2));
  options.last_frames = -1;
  CHECK_THROWS_WITH(hudor::reward::point_ot_rewards(human, robot, options), Catch::Contains("last_frames"));
}
