#pragma once
// The ArUco marker texture of the simulated table: cv::aruco::drawMarker into a PNG with a white
// quiet zone, written at run time (nothing binary is committed). Needs OpenCV (aruco, imgcodecs).

#include <filesystem>
#include <string>

#include <opencv2/aruco.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "hudor/sim/error.hpp"

namespace hudor::sim {

/// An ArUco marker as drawn on the table.
struct ArucoMarkerSpec {
  int dictionary = cv::aruco::DICT_6X6_250;
  int id = 189;                  // HuDOR's table marker
  double side_m = 0.05;          // the black square's side
  int cells = 8;                 // 6 x 6 data cells plus the black border
  int margin_cells = 1;          // white quiet zone around it, needed for detection
  int pixels_per_cell = 32;

  /// The side of the textured square including the quiet zone (m).
  [[nodiscard]] double textured_side_m() const { return side_m * (cells + 2.0 * margin_cells) / cells; }
};

/// Writes the marker (black on white, quiet zone included) as a grey PNG; throws SimError on failure.
inline void write_aruco_marker_png(const std::filesystem::path& file, const ArucoMarkerSpec& spec) {
  const cv::Ptr<cv::aruco::Dictionary> dictionary = cv::aruco::getPredefinedDictionary(spec.dictionary);
  if (spec.id < 0 || spec.id >= dictionary->bytesList.rows)
    throw SimError("ArucoMarkerSpec: id " + std::to_string(spec.id) + " is not in the dictionary");
  const int marker_px = spec.cells * spec.pixels_per_cell;
  const int margin_px = spec.margin_cells * spec.pixels_per_cell;
  cv::Mat marker;
  cv::aruco::drawMarker(dictionary, spec.id, marker_px, marker, 1);
  cv::Mat texture(marker_px + 2 * margin_px, marker_px + 2 * margin_px, CV_8UC1, cv::Scalar(255));
  marker.copyTo(texture(cv::Rect(margin_px, margin_px, marker_px, marker_px)));
  cv::Mat rgb;
  cv::cvtColor(texture, rgb, cv::COLOR_GRAY2BGR);
  if (!cv::imwrite(file.string(), rgb)) throw SimError(file.string() + ": cannot write the marker texture");
}

}  // namespace hudor::sim
