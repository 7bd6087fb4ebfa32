// Masks, query points and video subsampling.

#include <algorithm>
#include <filesystem>
#include <vector>

#include <catch2/catch.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <hudor/tracking/mask.hpp>
#include <hudor/tracking/query_points.hpp>
#include <hudor/tracking/video.hpp>

#include "hudor_test_support.hpp"

using namespace hudor::tracking;

namespace {

// A grey frame with an orange disc, a small orange square and a blue square.
cv::Mat coloured_frame() {
  cv::Mat frame(120, 160, CV_8UC3, cv::Scalar(128, 128, 128));
  cv::circle(frame, {50, 60}, 25, cv::Scalar(30, 110, 240), cv::FILLED);               // orange (BGR)
  cv::rectangle(frame, cv::Rect(120, 10, 12, 12), cv::Scalar(30, 110, 240), cv::FILLED);  // small orange
  cv::rectangle(frame, cv::Rect(110, 80, 30, 30), cv::Scalar(240, 80, 20), cv::FILLED);   // blue
  return frame;
}

const HsvRange k_orange{{5, 120, 100}, {20, 255, 255}};

}  // namespace

TEST_CASE("HSV range parses H,S,V:H,S,V and names a bad value", "[tracking][mask]") {
  const HsvRange r = parse_hsv_range("0,120,100:12,255,255");
  CHECK(r.lower == std::array<int, 3>{0, 120, 100});
  CHECK(r.upper == std::array<int, 3>{12, 255, 255});
  CHECK_THROWS_WITH(parse_hsv_range("0,120,100"), Catch::Contains("expected H,S,V:H,S,V"));
  CHECK_THROWS_WITH(parse_hsv_range("0,120,100:190,255,255"), Catch::Contains("H = 190"));
  CHECK_THROWS_WITH(parse_hsv_range("0,120,100:12,255,x"), Catch::Contains("'x' is not an integer"));
  CHECK_THROWS_WITH(parse_hsv_range("0,120,100:12,255,255,3"), Catch::Contains("not an integer"));
  CHECK_THROWS_WITH(parse_hsv_range("0,200,100:12,100,255"), Catch::Contains("lower S 200 exceeds upper 100"));
}

TEST_CASE("HSV segmentation keeps only the largest connected component", "[tracking][mask]") {
  const cv::Mat frame = coloured_frame();
  const cv::Mat raw = hsv_in_range(frame, k_orange);
  const cv::Mat mask = HsvSegmenter(k_orange).segment(frame);
  CHECK(raw.at<unsigned char>(15, 125) == 255);   // the small square is in range...
  CHECK(mask.at<unsigned char>(15, 125) == 0);    // ...but not the largest component
  CHECK(mask.at<unsigned char>(60, 50) == 255);   // the disc is
  CHECK(mask.at<unsigned char>(95, 125) == 0);    // blue is out of range
  cv::Mat disc = cv::Mat::zeros(frame.size(), CV_8UC1);
  cv::circle(disc, {50, 60}, 25, cv::Scalar(255), cv::FILLED);
  CHECK(cv::countNonZero(mask != disc) == 0);
}

TEST_CASE("HSV segmentation fills holes inside the object and wraps hue through 180", "[tracking][mask]") {
  cv::Mat frame = coloured_frame();
  cv::circle(frame, {50, 60}, 6, cv::Scalar(255, 255, 255), cv::FILLED);  // a white logo on the disc
  CHECK(HsvSegmenter(k_orange).segment(frame).at<unsigned char>(60, 50) == 255);
  CHECK(HsvSegmenter(k_orange, false).segment(frame).at<unsigned char>(60, 50) == 0);
  cv::Mat red(20, 20, CV_8UC3, cv::Scalar(0, 0, 0));
  red(cv::Rect(0, 0, 10, 20)).setTo(cv::Scalar(10, 0, 230));   // hue just below 180
  red(cv::Rect(10, 0, 10, 20)).setTo(cv::Scalar(0, 10, 230));  // hue just above 0
  CHECK(cv::countNonZero(hsv_in_range(red, parse_hsv_range("170,100,100:10,255,255"))) == 400);
}

TEST_CASE("HSV segmentation with nothing in range is an error naming the range", "[tracking][mask]") {
  const cv::Mat grey(50, 50, CV_8UC3, cv::Scalar(128, 128, 128));
  CHECK_THROWS_WITH(HsvSegmenter(k_orange).segment(grey), Catch::Contains("no pixel") && Catch::Contains("H 5-20"));
}

TEST_CASE("a mask's centroid is its pixels' mean, none when it is empty", "[tracking][mask]") {
  cv::Mat mask = cv::Mat::zeros(60, 80, CV_8UC1);
  CHECK(mask_centroid(mask).pixels == 0);
  CHECK_FALSE(mask_centroid(mask).centroid_px.has_value());
  // Columns 10..29 and rows 5..14: the centre of pixel (x, y) is at (x, y).
  mask(cv::Rect(10, 5, 20, 10)).setTo(255);
  // And one more pixel at (70, 50): the mean moves by (70 - 19.5) / 201 and (50 - 9.5) / 201.
  mask.at<std::uint8_t>(50, 70) = 255;
  const MaskCentroid c = mask_centroid(mask);
  CHECK(c.pixels == 201);
  REQUIRE(c.centroid_px.has_value());
  CHECK(c.centroid_px->x() == Approx((200 * 19.5 + 70) / 201));
  CHECK(c.centroid_px->y() == Approx((200 * 9.5 + 50) / 201));
}

TEST_CASE("the colour lookup's masks are hsv_in_range's, for a wrapping hue range too", "[tracking][mask]") {
  // Random colours (every pixel its own), and the test frame's flat regions.
  cv::Mat noise(97, 131, CV_8UC3);
  cv::randu(noise, cv::Scalar::all(0), cv::Scalar::all(256));
  for (const HsvRange& range : {k_orange, HsvRange{{170, 60, 40}, {8, 255, 255}}, HsvRange{}}) {
    const auto lookup = HsvLookup::shared(range);
    CHECK(HsvLookup::shared(range) == lookup);  // one table per range
    for (const cv::Mat& frame : {noise, coloured_frame()}) {
      cv::Mat mask;
      lookup->mask(frame, mask);
      CHECK(cv::countNonZero(mask != hsv_in_range(frame, range)) == 0);
    }
  }
  cv::Mat mask;
  CHECK_THROWS_AS(HsvLookup::shared(k_orange)->mask(cv::Mat(4, 4, CV_8UC1), mask), TrackingError);
}

TEST_CASE("a mask's bounding box and centroid come from one pass, as cv::moments gives them", "[tracking][mask]") {
  cv::Mat mask = cv::Mat::zeros(60, 80, CV_8UC1);
  cv::circle(mask, {30, 20}, 9, cv::Scalar(255), cv::FILLED);
  mask.at<std::uint8_t>(55, 70) = 7;  // any non-zero value counts
  const MaskCentroid c = mask_centroid(mask);
  const cv::Moments m = cv::moments(mask, true);
  REQUIRE(c.centroid_px);
  CHECK(c.pixels == static_cast<int>(m.m00));
  CHECK(c.centroid_px->x() == m.m10 / m.m00);
  CHECK(c.centroid_px->y() == m.m01 / m.m00);
  CHECK(c.bounds == cv::Rect(21, 11, 50, 45));
  CHECK(mask_centroid(cv::Mat::zeros(5, 5, CV_8UC1)).bounds.empty());
}

TEST_CASE("the closing near a mask's pixels is the whole frame's closing, at the frame's edges too", "[tracking][mask]") {
  const cv::Mat disc = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(11, 11));
  cv::RNG rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    cv::Mat mask = cv::Mat::zeros(90, 120, CV_8UC1);
    // Speckled blobs (holes for the closing to fill), some cut by the frame's edges.
    for (int k = 0; k < 3; ++k)
      cv::circle(mask, {rng.uniform(-10, 130), rng.uniform(-10, 100)}, rng.uniform(3, 25), cv::Scalar(255), cv::FILLED);
    for (int k = 0; k < 200; ++k) mask.at<std::uint8_t>(rng.uniform(0, 90), rng.uniform(0, 120)) = 0;
    cv::Mat whole, near;
    cv::morphologyEx(mask, whole, cv::MORPH_CLOSE, disc);
    close_near(mask, mask_centroid(mask).bounds, disc, near);
    CHECK(cv::countNonZero(whole != near) == 0);
  }
}

TEST_CASE("mask PNG is read as a binary mask and bad files are named", "[tracking][mask]") {
  const auto dir = std::filesystem::temp_directory_path() / "hudor_test_tracking_masks";
  std::filesystem::create_directories(dir);
  cv::Mat mask = cv::Mat::zeros(40, 60, CV_8UC1);
  mask(cv::Rect(10, 5, 20, 10)).setTo(1);  // any non-zero value counts
  REQUIRE(cv::imwrite((dir / "mask.png").string(), mask));
  const cv::Mat read = read_mask_png(dir / "mask.png", {60, 40});
  CHECK(cv::countNonZero(read) == 200);
  CHECK(read.at<unsigned char>(6, 11) == 255);
  CHECK_THROWS_WITH(read_mask_png(dir / "mask.png", {80, 40}), Catch::Contains("mask.png") && Catch::Contains("60x40"));
  CHECK_THROWS_WITH(read_mask_png(dir / "absent.png"), Catch::Contains("absent.png"));
  REQUIRE(cv::imwrite((dir / "empty.png").string(), cv::Mat::zeros(10, 10, CV_8UC1)));
  CHECK_THROWS_WITH(read_mask_png(dir / "empty.png"), Catch::Contains("no pixel set"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("grid query points are the reference lattice kept inside the mask", "[tracking][queries]") {
  cv::Mat mask = cv::Mat::zeros(480, 480, CV_8UC1);
  cv::circle(mask, {200, 240}, 60, cv::Scalar(255), cv::FILLED);
  const Eigen::Matrix2Xf points = grid_query_points(mask, 100);
  // The full lattice: 100 x 100 from 7.5 px to 472.5 px (margin 480 / 64).
  const Eigen::Matrix2Xf all = grid_query_points(cv::Mat(480, 480, CV_8UC1, cv::Scalar(255)), 100);
  REQUIRE(all.cols() == 10000);
  CHECK(all.row(0).minCoeff() == Approx(7.5));
  CHECK(all.row(0).maxCoeff() == Approx(472.5));
  long expected = 0;
  for (Eigen::Index n = 0; n < all.cols(); ++n)
    expected += mask.at<unsigned char>(static_cast<int>(std::lround(all(1, n))), static_cast<int>(std::lround(all(0, n)))) ? 1 : 0;
  CHECK(points.cols() == expected);
  for (Eigen::Index n = 0; n < points.cols(); ++n)
    CHECK(mask.at<unsigned char>(static_cast<int>(std::lround(points(1, n))), static_cast<int>(std::lround(points(0, n)))) == 255);
  // About the disc's share of the lattice (pi 60^2 / (465^2 / 99^2 px^2 per point)).
  CHECK(static_cast<double>(points.cols()) == Approx(M_PI * 60 * 60 / std::pow(465.0 / 99, 2)).epsilon(0.05));
  CHECK_THROWS_WITH(grid_query_points(mask, 1), Catch::Contains("grid size 1"));
}

TEST_CASE("farthest-point sampling returns exactly N points inside the mask, evenly spread", "[tracking][queries]") {
  cv::Mat mask = cv::Mat::zeros(100, 200, CV_8UC1);
  mask(cv::Rect(20, 30, 150, 40)).setTo(255);
  for (const int n : {1, 7, 64, 500}) {
    const Eigen::Matrix2Xf points = sampled_query_points(mask, n);
    REQUIRE(points.cols() == n);
    double closest_pair_px = 1e9;
    for (Eigen::Index i = 0; i < points.cols(); ++i) {
      CHECK(mask.at<unsigned char>(static_cast<int>(points(1, i)), static_cast<int>(points(0, i))) == 255);
      for (Eigen::Index j = 0; j < i; ++j) closest_pair_px = std::min<double>(closest_pair_px, (points.col(i) - points.col(j)).norm());
    }
    // FPS keeps points at least about the spacing of an even cover of the 150 x 40 area apart.
    if (n > 1) CHECK(closest_pair_px >= 0.5 * std::sqrt(150.0 * 40 / n));
  }
  CHECK_THROWS_WITH(sampled_query_points(mask, 6001), Catch::Contains("6001") && Catch::Contains("6000"));
  CHECK_THROWS_WITH(sampled_query_points(mask, 0), Catch::Contains("N = 0"));
}

TEST_CASE("farthest-point sampling picks the farthest candidate each time", "[tracking][queries]") {
  Eigen::Matrix2Xf candidates(2, 5);
  candidates << 0, 11, 5, 0, 6,  //
      0, 0, 1, 9, 5;
  // Centroid (4.4, 3): nearest is (5, 1); farthest from it (0, 9); then farthest from both (11, 0).
  const Eigen::Matrix2Xf chosen = farthest_point_sampling(candidates, 3);
  CHECK(chosen.col(0) == Eigen::Vector2f(5, 1));
  CHECK(chosen.col(1) == Eigen::Vector2f(0, 9));
  CHECK(chosen.col(2) == Eigen::Vector2f(11, 0));
}

TEST_CASE("subsampling on timestamps keeps the first frame at or after each reference time", "[tracking][video]") {
  std::vector<double> at_20_hz;
  for (int i = 0; i < 41; ++i) at_20_hz.push_back(0.05 * i);
  CHECK(subsample_on_timestamps(at_20_hz, 5.0) == std::vector<int>{0, 4, 8, 12, 16, 20, 24, 28, 32, 36, 40});
  // Irregular timestamps: reference times 0, 0.2, 0.4, 0.6.
  const std::vector<double> jittered{0.0, 0.09, 0.21, 0.3, 0.39, 0.41, 0.62};
  CHECK(subsample_on_timestamps(jittered, 5.0) == std::vector<int>{0, 2, 5, 6});
  CHECK_THROWS_WITH(subsample_on_timestamps(jittered, -1.0), Catch::Contains("must be positive"));
}

TEST_CASE("reading a missing or non-video file is an error naming it", "[tracking][video]") {
  CHECK_THROWS_WITH(read_video("/nonexistent/clip.mp4"), Catch::Contains("clip.mp4") && Catch::Contains("does not exist"));
  CHECK_THROWS_WITH(read_video(std::filesystem::temp_directory_path()), Catch::Contains("is a directory"));
  const auto not_video = std::filesystem::temp_directory_path() / "hudor_test_not_a_video.mp4";
  { std::FILE* f = std::fopen(not_video.c_str(), "w"); std::fputs("hello", f); std::fclose(f); }
  CHECK_THROWS_WITH(read_video(not_video), Catch::Contains("hudor_test_not_a_video.mp4"));
  std::filesystem::remove(not_video);
}

namespace {

// A stand-in for a prompt-driven model: knows one word and answers with the HSV segmentation.
struct OneWordSegmenter {
  int calls = 0;
  cv::Mat segment(const cv::Mat& bgr_frame, std::string_view prompt) {
    ++calls;
    if (prompt != "orange disc") throw TrackingError("OneWordSegmenter: unknown prompt '" + std::string(prompt) + "'");
    return HsvSegmenter(k_orange).segment(bgr_frame);
  }
};

template <ObjectSegmenter S>
cv::Mat first_frame_mask(S& segmenter, const cv::Mat& frame) {
  return segmenter.segment(frame);
}

}  // namespace

TEST_CASE("a prompt-driven segmenter with its prompt bound serves as an object segmenter", "[tracking][mask]") {
  static_assert(PromptSegmenter<OneWordSegmenter>);
  static_assert(!ObjectSegmenter<OneWordSegmenter>);
  static_assert(ObjectSegmenter<Prompted<OneWordSegmenter>>);
  Prompted<OneWordSegmenter> segmenter(OneWordSegmenter{}, "orange disc");
  const cv::Mat frame = coloured_frame();
  const cv::Mat mask = first_frame_mask(segmenter, frame);
  CHECK(cv::countNonZero(mask != HsvSegmenter(k_orange).segment(frame)) == 0);
  Prompted<OneWordSegmenter> unknown(OneWordSegmenter{}, "blue box");
  CHECK_THROWS_WITH(first_frame_mask(unknown, frame), Catch::Contains("blue box"));
}
