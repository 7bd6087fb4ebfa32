#pragma once
// The camera frames of a demonstration folder (docs/demonstration_format.md), read and written
// with OpenCV: a video file or an image sequence frames/000000.png ... The rest of the format is
// Eigen-only, in hudor/retarget/demonstration.hpp.

#include <filesystem>
#include <span>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "hudor/core/files.hpp"
#include "hudor/core/png.hpp"
#include "hudor/retarget/demonstration.hpp"
#include "hudor/retarget/error.hpp"

namespace hudor::vision {

/// Reads a demonstration's frames in order (videos decode sequentially; images by index).
class DemonstrationFrameReader {
 public:
  DemonstrationFrameReader(const std::filesystem::path& dir, const retarget::Demonstration& demo)
      : path_(dir / demo.frames.path), source_(demo.frames.source), extension_(demo.frames.image_extension), count_(demo.frames.size()),
        size_(demo.intrinsics.width_px, demo.intrinsics.height_px) {
    if (source_ == retarget::FrameSource::video && !video_.open(path_.string(), cv::CAP_FFMPEG))  // FFmpeg: see tracking/video.hpp
      throw retarget::RetargetError(path_.string() + ": cannot open the video");
  }

  [[nodiscard]] int size() const { return count_; }

  /// The next frame (BGR, 8-bit), or an empty Mat after the last one a video holds. Throws
  /// RetargetError naming the file (and the frame of a video) when it cannot be read, a PNG is
  /// truncated or corrupt (checked before the decoder sees it), or the frame's size is not the
  /// camera's (camera.json).
  [[nodiscard]] cv::Mat next() {
    cv::Mat frame;
    std::string where;
    if (source_ == retarget::FrameSource::video) {
      video_.read(frame);
      where = path_.string() + ": frame " + std::to_string(next_);
    } else if (next_ < count_ || std::filesystem::exists(image_path(next_))) {
      const std::filesystem::path file = image_path(next_);
      where = file.string();
      const std::string bytes = read_file<retarget::RetargetError>(file);
      if (extension_ == ".png")
        if (const std::string problem = png_problem(bytes); !problem.empty()) throw retarget::RetargetError(where + ": " + problem);
      frame = cv::imdecode(cv::Mat(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data())), cv::IMREAD_COLOR);
      if (frame.empty()) throw retarget::RetargetError(where + ": cannot decode the image");
    }
    if (!frame.empty() && size_.width > 0 && frame.size() != size_)
      throw retarget::RetargetError(where + ": the frame is " + std::to_string(frame.cols) + "x" + std::to_string(frame.rows) + " px, but " +
                                    retarget::DemonstrationFiles::camera + " says " + std::to_string(size_.width) + "x" +
                                    std::to_string(size_.height) + ": every frame must be the camera's size");
    if (!frame.empty()) ++next_;
    return frame;
  }

  /// The index the next call to next() returns.
  [[nodiscard]] int position() const { return next_; }

 private:
  [[nodiscard]] std::filesystem::path image_path(int k) const { return path_ / retarget::image_frame_name(k, extension_); }

  std::filesystem::path path_;
  retarget::FrameSource source_;
  std::string extension_;
  int count_;
  cv::Size size_;  ///< the camera's (camera.json), which every frame must have
  int next_ = 0;
  cv::VideoCapture video_;
};

/// Checks that the folder holds exactly one frame per timestamp, each of the intrinsics' size;
/// throws RetargetError naming the file, the frame and the value ("frames without timestamps").
inline void check_demonstration_frames(const std::filesystem::path& dir, const retarget::Demonstration& demo) {
  DemonstrationFrameReader reader(dir, demo);
  const std::string where = (dir / demo.frames.path).string();
  int count = 0;
  for (cv::Mat frame = reader.next(); !frame.empty(); frame = reader.next()) ++count;  // the reader checks each frame's size
  if (count != demo.frames.size())
    throw retarget::RetargetError(where + ": " + std::to_string(count) + " frames but " + retarget::DemonstrationFiles::frame_timestamps + " has " +
                                  std::to_string(demo.frames.size()) + " timestamps" +
                                  (count > demo.frames.size() ? ": frames without timestamps" : ": timestamps without frames"));
}

/// Writes `frames` (BGR 8-bit, one per timestamp) where `demo.frames` says, creating folders.
/// Videos are written with `fourcc` (mp4v by default) at `video_fps`; playback speed only, the
/// timestamps stay in frame_timestamps.csv.
inline void write_demonstration_frames(const std::filesystem::path& dir, const retarget::Demonstration& demo, std::span<const cv::Mat> frames,
                                       double video_fps = 30.0, int fourcc = cv::VideoWriter::fourcc('m', 'p', '4', 'v')) {
  const std::filesystem::path path = dir / demo.frames.path;
  if (static_cast<int>(frames.size()) != demo.frames.size())
    throw retarget::RetargetError(path.string() + ": " + std::to_string(frames.size()) + " frames given for " +
                                  std::to_string(demo.frames.size()) + " timestamps");
  if (demo.frames.source == retarget::FrameSource::images) {
    std::filesystem::create_directories(path);
    for (std::size_t k = 0; k < frames.size(); ++k) {
      const auto file = path / retarget::image_frame_name(static_cast<int>(k), demo.frames.image_extension);
      if (!cv::imwrite(file.string(), frames[k])) throw retarget::RetargetError(file.string() + ": cannot write the image");
    }
    return;
  }
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  if (frames.empty()) throw retarget::RetargetError(path.string() + ": no frames to write");
  cv::VideoWriter writer(path.string(), fourcc, video_fps, frames.front().size(), frames.front().channels() == 3);
  if (!writer.isOpened()) throw retarget::RetargetError(path.string() + ": cannot open the video for writing");
  for (const auto& frame : frames) writer.write(frame);
}

}  // namespace hudor::vision
