#pragma once
// Reading a video into memory, optionally subsampled on its timestamps to a fixed rate (the paper
// tracks at 5 Hz). Subsampling follows the group's preprocessor: for each reference time
// t_0 + k / rate, the first frame whose timestamp is at or after it.

#include <cmath>
#include <filesystem>
#include <system_error>
#include <sstream>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "hudor/core/files.hpp"
#include "hudor/tracking/error.hpp"

namespace hudor::tracking {

namespace internal {

inline std::string format_hz(double hz) {
  std::ostringstream out;
  out << hz << " Hz";
  return out.str();
}

}  // namespace internal

/// Frames (8-bit BGR) with their timestamps (seconds from the first frame).
struct VideoFrames {
  std::vector<cv::Mat> frames;
  std::vector<double> timestamps_s;
  std::vector<int> source_indices;  ///< index of each frame in the original video
  double native_rate_hz = 0;        ///< the video's own rate, from its timestamps
};

/// Indices of the frames kept when subsampling to rate_hz: for k = 0, 1, ..., the first frame at
/// or after timestamps_s[0] + k / rate_hz, each frame at most once. Timestamps must increase.
inline std::vector<int> subsample_on_timestamps(std::span<const double> timestamps_s, double rate_hz) {
  if (!(rate_hz > 0) || !std::isfinite(rate_hz))
    throw TrackingError("rate " + internal::format_hz(rate_hz) + " must be positive");
  std::vector<int> kept;
  if (timestamps_s.empty()) return kept;
  const double period_s = 1.0 / rate_hz;
  const double tolerance_s = 1e-6;  // timestamps come rounded to microseconds or milliseconds
  long k = 0;
  for (std::size_t i = 0; i < timestamps_s.size(); ++i) {
    if (timestamps_s[i] + tolerance_s < timestamps_s[0] + static_cast<double>(k) * period_s) continue;
    kept.push_back(static_cast<int>(i));
    while (timestamps_s[0] + static_cast<double>(k) * period_s <= timestamps_s[i] + tolerance_s) ++k;
  }
  return kept;
}

/// Reads every frame of a video; with rate_hz != 0, keeps those of subsample_on_timestamps. Throws
/// TrackingError naming the file when it cannot be opened, holds no frame, has timestamps that do
/// not increase, or when rate_hz exceeds its own rate.
inline VideoFrames read_video(const std::filesystem::path& path, double rate_hz = 0) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw TrackingError("video file '" + path.string() + "' is a directory, not a video");
  if (const std::string problem = input_file_problem(path); !problem.empty()) throw TrackingError("video file '" + path.string() + "' " + problem);
  // FFmpeg, the backend that decodes video files: letting OpenCV probe every backend also starts
  // the camera ones (gphoto2 scans USB and leaks what it found, as LeakSanitizer reports).
  cv::VideoCapture capture(path.string(), cv::CAP_FFMPEG);
  if (!capture.isOpened()) throw TrackingError("video file '" + path.string() + "' cannot be opened as a video");
  const double container_fps = capture.get(cv::CAP_PROP_FPS);
  VideoFrames all;
  cv::Mat frame;
  while (capture.read(frame)) {
    if (frame.empty()) break;
    if (frame.type() != CV_8UC3)
      throw TrackingError("video file '" + path.string() + "': frame " + std::to_string(all.frames.size()) +
                          " is not 8-bit BGR");
    all.timestamps_s.push_back(capture.get(cv::CAP_PROP_POS_MSEC) * 1e-3);
    all.source_indices.push_back(static_cast<int>(all.frames.size()));
    all.frames.push_back(frame.clone());
  }
  if (all.frames.empty()) throw TrackingError("video file '" + path.string() + "' holds no frame");
  bool increasing = true;
  for (std::size_t i = 1; i < all.timestamps_s.size(); ++i)
    increasing = increasing && all.timestamps_s[i] > all.timestamps_s[i - 1];
  if (!increasing) {
    // Some containers report no timestamps; fall back on the container's rate when it has one.
    if (!(container_fps > 0))
      throw TrackingError("video file '" + path.string() + "': timestamps do not increase and no frame rate is stored");
    for (std::size_t i = 0; i < all.timestamps_s.size(); ++i) all.timestamps_s[i] = static_cast<double>(i) / container_fps;
  }
  const double t0 = all.timestamps_s.front();
  for (double& t : all.timestamps_s) t -= t0;
  all.native_rate_hz = all.frames.size() > 1
                           ? static_cast<double>(all.frames.size() - 1) / all.timestamps_s.back()
                           : container_fps;
  if (rate_hz == 0) return all;
  if (rate_hz > all.native_rate_hz * (1 + 1e-3))
    throw TrackingError("rate " + internal::format_hz(rate_hz) + " exceeds the " + internal::format_hz(all.native_rate_hz) +
                        " of video file '" + path.string() + "'");
  VideoFrames kept;
  kept.native_rate_hz = all.native_rate_hz;
  for (const int i : subsample_on_timestamps(all.timestamps_s, rate_hz)) {
    kept.frames.push_back(all.frames[static_cast<std::size_t>(i)]);
    kept.timestamps_s.push_back(all.timestamps_s[static_cast<std::size_t>(i)]);
    kept.source_indices.push_back(i);
  }
  return kept;
}

}  // namespace hudor::tracking
