#pragma once
// Pictures of tracks for a person to look at: points drawn on their frames (visible points filled
// green, invisible ones as red rings at their last estimate; a frame with no point visible, where
// the object's position is unknown, says so and shows no estimate), as an overlay video or a
// contact sheet (a grid of evenly spaced frames in one PNG), each written atomically; whether
// they can be written is checked before the tracking (check_image_output, check_video_output).

#include <algorithm>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "hudor/core/files.hpp"
#include "hudor/tracking/error.hpp"
#include "hudor/tracking/point_tracks.hpp"

namespace hudor::tracking {

namespace internal {

inline void check_frames_match(std::span<const cv::Mat> frames, const PointTracksf& tracks, const char* who) {
  if (frames.empty()) throw TrackingError(std::string(who) + ": no frames");
  if (static_cast<int>(frames.size()) != tracks.num_frames())
    throw TrackingError(std::string(who) + ": " + std::to_string(frames.size()) + " frames but the tracks hold " +
                        std::to_string(tracks.num_frames()));
}

}  // namespace internal

/// Frame t of the tracks drawn on a copy of its BGR frame, with the frame number.
inline cv::Mat draw_tracks(const cv::Mat& bgr_frame, const PointTracksf& tracks, int t, int label = -1) {
  cv::Mat out = bgr_frame.channels() == 3 ? bgr_frame.clone() : cv::Mat();
  if (bgr_frame.channels() == 1) cv::cvtColor(bgr_frame, out, cv::COLOR_GRAY2BGR);
  const int radius = std::max(2, out.cols / 160);
  const int visible = static_cast<int>(tracks.visible.row(t).count());
  for (int n = 0; n < tracks.num_points() && visible > 0; ++n) {
    const auto p = tracks.point(t, n);
    const cv::Point centre(cvRound(p.x()), cvRound(p.y()));
    if (tracks.visible(t, n))
      cv::circle(out, centre, radius, cv::Scalar(0, 220, 0), cv::FILLED, cv::LINE_AA);
    else
      cv::circle(out, centre, radius, cv::Scalar(0, 0, 255), 1, cv::LINE_AA);
  }
  const std::string text = "frame " + std::to_string(label < 0 ? t : label) +
                           (visible > 0 ? "  visible " + std::to_string(visible) + "/" + std::to_string(tracks.num_points()) : "  object unknown");
  cv::putText(out, text, cv::Point(8, 24), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(out, text, cv::Point(8, 24), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  return out;
}

/// A grid of up to `tiles` evenly spaced frames (first and last included) with their tracks drawn,
/// `columns` wide, each tile scaled to tile_width_px.
inline cv::Mat contact_sheet(std::span<const cv::Mat> frames, const PointTracksf& tracks, int tiles = 12,
                             int columns = 4, int tile_width_px = 320) {
  internal::check_frames_match(frames, tracks, "contact sheet");
  if (tiles < 1 || columns < 1 || tile_width_px < 16)
    throw TrackingError("contact sheet: tiles, columns and tile width must be positive");
  const int count = std::min<int>(tiles, static_cast<int>(frames.size()));
  const int rows = (count + columns - 1) / columns;
  const double scale = static_cast<double>(tile_width_px) / frames[0].cols;
  const cv::Size tile(tile_width_px, cvRound(frames[0].rows * scale));
  cv::Mat sheet(tile.height * rows, tile.width * std::min(columns, count), CV_8UC3, cv::Scalar(40, 40, 40));
  for (int i = 0; i < count; ++i) {
    const int t = count == 1 ? 0 : static_cast<int>(std::lround(i * (frames.size() - 1.0) / (count - 1)));
    cv::Mat drawn = draw_tracks(frames[static_cast<std::size_t>(t)], tracks, t), small;
    cv::resize(drawn, small, tile, 0, 0, cv::INTER_AREA);
    small.copyTo(sheet(cv::Rect((i % columns) * tile.width, (i / columns) * tile.height, tile.width, tile.height)));
  }
  return sheet;
}

/// Throws TrackingError naming path unless OpenCV writes images of its extension (.png, .jpg, ...):
/// checked before the work whose result it is.
inline void check_image_output(const std::filesystem::path& path, const std::string& what) {
  bool ok = false;
  try {
    ok = cv::haveImageWriter(path.string());
  } catch (const cv::Exception&) {
  }
  if (!ok)
    throw TrackingError(what + " '" + path.string() + "': OpenCV cannot write images with the extension '" + path.extension().string() +
                        "' (use .png or .jpg)");
}

/// Throws TrackingError naming path unless an MPEG-4 video can be written there: a small one is
/// written in a temporary folder beside it and removed (before the work whose result it is).
inline void check_video_output(const std::filesystem::path& path, const std::string& what) {
  bool ok = false;
  try {
    std::error_code ec;
    const TemporaryFolder probe(std::filesystem::absolute(path, ec).parent_path(), path.filename().string());
    cv::VideoWriter writer((probe.path() / path.filename()).string(), cv::VideoWriter::fourcc('m', 'p', '4', 'v'), 5.0, cv::Size(16, 16), true);
    ok = writer.isOpened();
  } catch (const std::exception&) {
  }
  if (!ok)
    throw TrackingError(what + " '" + path.string() + "': cannot write an MPEG-4 video there (use a writable folder and .mp4 or .avi)");
}

/// Writes an image (PNG by extension) atomically; throws TrackingError naming the file when it cannot.
inline void write_image(const std::filesystem::path& path, const cv::Mat& image) {
  write_atomically<TrackingError>(path, [&](const std::filesystem::path& tmp) {
    bool ok = false;
    try {
      ok = cv::imwrite(tmp.string(), image);
    } catch (const cv::Exception& e) {
      throw TrackingError("image file '" + path.string() + "' cannot be written: " + join_lines(e.what()));
    }
    if (!ok) throw TrackingError("image file '" + path.string() + "' cannot be written");
  });
}

/// Writes the frames with their tracks drawn as an MPEG-4 video at rate_hz, atomically.
inline void write_overlay_video(const std::filesystem::path& path, std::span<const cv::Mat> frames,
                                const PointTracksf& tracks, double rate_hz) {
  internal::check_frames_match(frames, tracks, "overlay video");
  if (!(rate_hz > 0)) throw TrackingError("overlay video: rate " + std::to_string(rate_hz) + " Hz must be positive");
  write_atomically<TrackingError>(path, [&](const std::filesystem::path& tmp) {
    cv::VideoWriter writer(tmp.string(), cv::VideoWriter::fourcc('m', 'p', '4', 'v'), rate_hz, frames[0].size(), true);
    if (!writer.isOpened()) throw TrackingError("video file '" + path.string() + "' cannot be written");
    for (int t = 0; t < tracks.num_frames(); ++t) writer.write(draw_tracks(frames[static_cast<std::size_t>(t)], tracks, t));
  });
}

}  // namespace hudor::tracking
