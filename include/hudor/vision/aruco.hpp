#pragma once
// ArUco marker detection with subpixel corners. This is the only file that touches OpenCV's
// ArUco API, which changed in 4.7 (cv::aruco::ArucoDetector, Dictionary by value,
// generateImageMarker): both are handled here, so the rest of hudor is unaffected.
//
// The reference set-up (HuDOR, utils/constants.py): dictionary DICT_6X6_250, hand marker 181,
// table marker 189, 5 cm markers.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/aruco.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/version.hpp>
#include <opencv2/imgproc.hpp>

#include "hudor/core/error.hpp"

#if CV_VERSION_MAJOR > 4 || (CV_VERSION_MAJOR == 4 && CV_VERSION_MINOR >= 7)
#define HUDOR_ARUCO_DETECTOR_API 1
#include <opencv2/objdetect/aruco_detector.hpp>
#else
#define HUDOR_ARUCO_DETECTOR_API 0
#endif

namespace hudor::vision {

/// The calibration component's exception: bad images, failed detections, degenerate solves.
class CalibrationError : public hudor::Error {
 public:
  using hudor::Error::Error;
};

/// Marker ids and size of the reference set-up.
struct ReferenceMarkers {
  static constexpr int dictionary = cv::aruco::DICT_6X6_250;
  static constexpr int hand_id = 181;
  static constexpr int table_id = 189;
  static constexpr int reward_id = 180;
  static constexpr double length_m = 0.05;  ///< side of the black square
};

/// One detected marker.
struct MarkerDetection {
  int id = -1;
  /// Corners in pixels (x right, y down, the top-left pixel's centre at (0, 0)) in ArUco's order:
  /// the marker's top-left, top-right, bottom-right, bottom-left.
  Eigen::Matrix<double, 2, 4> corners_px = Eigen::Matrix<double, 2, 4>::Zero();
};

struct MarkerDetectorOptions {
  int dictionary = ReferenceMarkers::dictionary;  ///< a cv::aruco::PREDEFINED_DICTIONARY_NAME
  bool subpixel_corners = true;                   ///< CORNER_REFINE_SUBPIX
  int corner_window_px = 5;                       ///< half-size of the subpixel search window
  int corner_max_iterations = 50;
  double corner_min_accuracy_px = 0.01;
};

/// Detects the markers of one dictionary in images (grayscale or BGR, 8-bit).
class MarkerDetector {
 public:
  explicit MarkerDetector(const MarkerDetectorOptions& options = {}) : options_(options) {
    if (options.dictionary < 0 || options.dictionary > cv::aruco::DICT_APRILTAG_36h11)
      throw CalibrationError("MarkerDetectorOptions.dictionary: " + std::to_string(options.dictionary) +
                             " is not a predefined ArUco dictionary");
#if HUDOR_ARUCO_DETECTOR_API
    cv::aruco::DetectorParameters parameters;
    configure(parameters);
    detector_ = cv::aruco::ArucoDetector(cv::aruco::getPredefinedDictionary(options.dictionary), parameters);
#else
    dictionary_ = cv::aruco::getPredefinedDictionary(options.dictionary);
    parameters_ = cv::aruco::DetectorParameters::create();
    configure(*parameters_);
#endif
  }

  /// All markers found in `image`, in OpenCV's order.
  [[nodiscard]] std::vector<MarkerDetection> detect(const cv::Mat& image) const {
    if (image.empty()) throw CalibrationError("MarkerDetector::detect: empty image");
    if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3))
      throw CalibrationError("MarkerDetector::detect: expected an 8-bit grayscale or BGR image, got type " + std::to_string(image.type()));
    std::vector<std::vector<cv::Point2f>> corners;
    std::vector<int> ids;
#if HUDOR_ARUCO_DETECTOR_API
    detector_.detectMarkers(image, corners, ids);
#else
    cv::aruco::detectMarkers(image, dictionary_, corners, ids, parameters_);
#endif
    std::vector<MarkerDetection> detections(ids.size());
    for (std::size_t i = 0; i < ids.size(); ++i) {
      detections[i].id = ids[i];
      for (int c = 0; c < 4; ++c) detections[i].corners_px.col(c) << corners[i][static_cast<std::size_t>(c)].x, corners[i][static_cast<std::size_t>(c)].y;
    }
    return detections;
  }

  /// The marker `id` in `image`, if found (the first, should the id appear twice).
  [[nodiscard]] std::optional<MarkerDetection> detect(const cv::Mat& image, int id) const {
    for (const auto& d : detect(image))
      if (d.id == id) return d;
    return std::nullopt;
  }

  [[nodiscard]] const MarkerDetectorOptions& options() const { return options_; }

 private:
  template <class Parameters>
  void configure(Parameters& p) const {
    p.cornerRefinementMethod = options_.subpixel_corners ? cv::aruco::CORNER_REFINE_SUBPIX : cv::aruco::CORNER_REFINE_NONE;
    p.cornerRefinementWinSize = options_.corner_window_px;
    p.cornerRefinementMaxIterations = options_.corner_max_iterations;
    p.cornerRefinementMinAccuracy = options_.corner_min_accuracy_px;
  }

  MarkerDetectorOptions options_;
#if HUDOR_ARUCO_DETECTOR_API
  cv::aruco::ArucoDetector detector_;
#else
  cv::Ptr<cv::aruco::Dictionary> dictionary_;
  cv::Ptr<cv::aruco::DetectorParameters> parameters_;
#endif
};

/// The image of marker `id` (8-bit, side_px square, black border included), e.g. to print or
/// to render synthetic views.
[[nodiscard]] inline cv::Mat marker_image(int id, int side_px, int dictionary = ReferenceMarkers::dictionary, int border_bits = 1) {
  cv::Mat image;
#if HUDOR_ARUCO_DETECTOR_API
  cv::aruco::generateImageMarker(cv::aruco::getPredefinedDictionary(dictionary), id, side_px, image, border_bits);
#else
  cv::aruco::drawMarker(cv::aruco::getPredefinedDictionary(dictionary), id, side_px, image, border_bits);
#endif
  return image;
}

}  // namespace hudor::vision
