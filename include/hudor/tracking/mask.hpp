#pragma once
// Object masks of the first frame: where the query points are placed. Two sources need no model:
// a PNG made elsewhere (for example by Lang-SAM or SAM, as the paper does) and an HSV colour range
// with its largest connected component. A prompt-driven segmenter (the paper's "orange card"
// through Lang-SAM) needs model weights this library cannot load; it plugs in through the
// ObjectSegmenter concept below.
//
// A mask is a CV_8UC1 image of the frame's size: 255 on the object, 0 elsewhere.

#include <algorithm>
#include <array>
#include <charconv>
#include <concepts>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "hudor/core/files.hpp"
#include "hudor/core/png.hpp"
#include "hudor/tracking/error.hpp"

namespace hudor::tracking {

/// Anything that turns a BGR frame into an object mask (CV_8UC1, 255 on the object). A
/// prompt-driven segmenter keeps its prompt as a member and satisfies the same concept.
template <class S>
concept ObjectSegmenter = requires(S& segmenter, const cv::Mat& bgr_frame) {
  { segmenter.segment(bgr_frame) } -> std::convertible_to<cv::Mat>;
};

/// A segmenter driven by a text prompt (Lang-SAM's "orange card"): segment(frame, prompt).
template <class S>
concept PromptSegmenter = requires(S& segmenter, const cv::Mat& bgr_frame, std::string_view prompt) {
  { segmenter.segment(bgr_frame, prompt) } -> std::convertible_to<cv::Mat>;
};

/// A PromptSegmenter with its prompt bound: an ObjectSegmenter wherever one is expected.
template <PromptSegmenter S>
class Prompted {
 public:
  Prompted(S segmenter, std::string prompt) : segmenter_(std::move(segmenter)), prompt_(std::move(prompt)) {}
  [[nodiscard]] cv::Mat segment(const cv::Mat& bgr_frame) { return segmenter_.segment(bgr_frame, prompt_); }
  [[nodiscard]] const std::string& prompt() const { return prompt_; }

 private:
  S segmenter_;
  std::string prompt_;
};

/// An HSV box in OpenCV's ranges: H in [0, 180], S and V in [0, 255], bounds inclusive. When
/// lower[0] > upper[0] the hue range wraps through 180/0 (reds).
struct HsvRange {
  std::array<int, 3> lower{0, 0, 0};
  std::array<int, 3> upper{180, 255, 255};
};

namespace internal {

inline std::array<int, 3> parse_hsv_triple(std::string_view text, std::string_view whole) {
  std::array<int, 3> out{};
  std::size_t start = 0;
  for (int i = 0; i < 3; ++i) {
    const std::size_t comma = i < 2 ? text.find(',', start) : text.size();
    if (comma == std::string_view::npos)
      throw TrackingError("HSV range '" + std::string(whole) + "': expected H,S,V:H,S,V");
    const std::string_view field = text.substr(start, comma - start);
    const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), out[i]);
    if (ec != std::errc() || end != field.data() + field.size() || field.empty())
      throw TrackingError("HSV range '" + std::string(whole) + "': '" + std::string(field) +
                          "' is not an integer");
    start = comma + 1;
  }
  return out;
}

}  // namespace internal

/// Parses "H,S,V:H,S,V" (lower:upper), e.g. "0,120,100:12,255,255". Throws TrackingError naming the
/// value when malformed or out of OpenCV's ranges.
inline HsvRange parse_hsv_range(std::string_view text) {
  const std::size_t colon = text.find(':');
  if (colon == std::string_view::npos || text.find(':', colon + 1) != std::string_view::npos)
    throw TrackingError("HSV range '" + std::string(text) + "': expected H,S,V:H,S,V");
  HsvRange range{internal::parse_hsv_triple(text.substr(0, colon), text),
                 internal::parse_hsv_triple(text.substr(colon + 1), text)};
  constexpr std::array<int, 3> k_max{180, 255, 255};
  constexpr std::array<const char*, 3> k_name{"H", "S", "V"};
  for (int c = 0; c < 3; ++c) {
    for (const int v : {range.lower[c], range.upper[c]})
      if (v < 0 || v > k_max[c])
        throw TrackingError("HSV range '" + std::string(text) + "': " + k_name[c] + " = " +
                            std::to_string(v) + " is outside [0, " + std::to_string(k_max[c]) + "]");
    if (c > 0 && range.lower[c] > range.upper[c])
      throw TrackingError("HSV range '" + std::string(text) + "': lower " + k_name[c] + " " +
                          std::to_string(range.lower[c]) + " exceeds upper " + std::to_string(range.upper[c]));
  }
  return range;
}

/// The pixels of a BGR frame inside an HSV range (CV_8UC1, 255 inside), before any clean-up.
inline cv::Mat hsv_in_range(const cv::Mat& bgr_frame, const HsvRange& range) {
  if (bgr_frame.empty() || bgr_frame.type() != CV_8UC3)
    throw TrackingError("HSV segmentation: the frame must be a non-empty 8-bit BGR image");
  cv::Mat hsv, mask;
  cv::cvtColor(bgr_frame, hsv, cv::COLOR_BGR2HSV);
  const auto& lo = range.lower;
  const auto& hi = range.upper;
  if (lo[0] <= hi[0]) {
    cv::inRange(hsv, cv::Scalar(lo[0], lo[1], lo[2]), cv::Scalar(hi[0], hi[1], hi[2]), mask);
  } else {
    cv::Mat upper_part;
    cv::inRange(hsv, cv::Scalar(lo[0], lo[1], lo[2]), cv::Scalar(180, hi[1], hi[2]), mask);
    cv::inRange(hsv, cv::Scalar(0, lo[1], lo[2]), cv::Scalar(hi[0], hi[1], hi[2]), upper_part);
    mask |= upper_part;
  }
  return mask;
}

/// hsv_in_range through a table of every 8-bit BGR colour, one bit each (2 MiB), filled once by
/// hsv_in_range itself, so its masks are hsv_in_range's exactly: a frame costs one lookup a pixel
/// instead of a colour conversion and a range test (the tracker that masks every frame of every
/// episode uses it). shared() keeps one table per range for the whole process (thread-safe).
class HsvLookup {
 public:
  explicit HsvLookup(const HsvRange& range) : range_(range), bits_(std::size_t{1} << 18, 0) {
    // Every colour once: 4096 x 4096 pixels, b g r = the pixel index's bytes, 256 rows at a time.
    constexpr int k_side = 4096, k_rows = 256;
    cv::Mat colours(k_rows, k_side, CV_8UC3);
    for (int y0 = 0; y0 < k_side; y0 += k_rows) {
      for (int y = 0; y < k_rows; ++y) {
        std::uint8_t* row = colours.ptr<std::uint8_t>(y);
        for (int x = 0; x < k_side; ++x) {
          const std::uint32_t index = static_cast<std::uint32_t>(y0 + y) * k_side + static_cast<std::uint32_t>(x);
          row[3 * x] = static_cast<std::uint8_t>(index >> 16);
          row[3 * x + 1] = static_cast<std::uint8_t>(index >> 8);
          row[3 * x + 2] = static_cast<std::uint8_t>(index);
        }
      }
      const cv::Mat in = hsv_in_range(colours, range);
      for (int y = 0; y < k_rows; ++y) {
        const std::uint8_t* row = in.ptr<std::uint8_t>(y);
        for (int x = 0; x < k_side; ++x)
          if (row[x] != 0) {
            const std::uint32_t index = static_cast<std::uint32_t>(y0 + y) * k_side + static_cast<std::uint32_t>(x);
            bits_[index >> 6] |= std::uint64_t{1} << (index & 63);
          }
      }
    }
  }

  /// The table of a range, built on first use and kept for the process.
  [[nodiscard]] static std::shared_ptr<const HsvLookup> shared(const HsvRange& range) {
    static std::mutex mutex;
    static std::vector<std::shared_ptr<const HsvLookup>> tables;
    const std::lock_guard<std::mutex> lock(mutex);
    for (const auto& t : tables)
      if (t->range().lower == range.lower && t->range().upper == range.upper) return t;
    tables.push_back(std::make_shared<const HsvLookup>(range));
    return tables.back();
  }

  /// hsv_in_range(bgr_frame, range()) into mask (reallocated only when its size or type differs).
  void mask(const cv::Mat& bgr_frame, cv::Mat& mask) const {
    if (bgr_frame.empty() || bgr_frame.type() != CV_8UC3)
      throw TrackingError("HSV segmentation: the frame must be a non-empty 8-bit BGR image");
    mask.create(bgr_frame.size(), CV_8UC1);
    for (int y = 0; y < bgr_frame.rows; ++y) {
      const std::uint8_t* in = bgr_frame.ptr<std::uint8_t>(y);
      std::uint8_t* out = mask.ptr<std::uint8_t>(y);
      for (int x = 0; x < bgr_frame.cols; ++x) {
        const std::uint32_t index = std::uint32_t{in[3 * x]} << 16 | std::uint32_t{in[3 * x + 1]} << 8 | in[3 * x + 2];
        out[x] = static_cast<std::uint8_t>(-static_cast<int>((bits_[index >> 6] >> (index & 63)) & 1));
      }
    }
  }

  [[nodiscard]] const HsvRange& range() const { return range_; }

 private:
  HsvRange range_;
  std::vector<std::uint64_t> bits_;
};

/// The centroid (px) of a binary mask's non-zero pixels, how many there are and their bounding
/// box; no centroid (and an empty box) when the mask is empty.
struct MaskCentroid {
  int pixels = 0;
  std::optional<Eigen::Vector2d> centroid_px;
  cv::Rect bounds;
};
/// One pass over a CV_8UC1 mask: the sums are integers, so the centroid is exactly cv::moments'
/// m10 / m00, m01 / m00.
[[nodiscard]] inline MaskCentroid mask_centroid(const cv::Mat& mask) {
  if (mask.type() != CV_8UC1) throw TrackingError("mask_centroid: the mask must be a CV_8UC1 image");
  MaskCentroid c;
  std::int64_t sum_x = 0, sum_y = 0;
  int x_min = mask.cols, x_max = -1, y_min = mask.rows, y_max = -1;
  for (int y = 0; y < mask.rows; ++y) {
    const std::uint8_t* row = mask.ptr<std::uint8_t>(y);
    int count = 0;
    std::int64_t row_x = 0;
    for (int x = 0; x < mask.cols; ++x) {  // branch-free: vectorised
      const int on = row[x] != 0;
      count += on;
      row_x += on * x;
    }
    if (count == 0) continue;
    c.pixels += count;
    sum_x += row_x;
    sum_y += static_cast<std::int64_t>(count) * y;
    y_min = std::min(y_min, y);
    y_max = y;
    int first = 0, last = mask.cols - 1;
    while (row[first] == 0) ++first;
    while (row[last] == 0) --last;
    x_min = std::min(x_min, first);
    x_max = std::max(x_max, last);
  }
  if (c.pixels > 0) {
    const double m00 = c.pixels;
    c.centroid_px = Eigen::Vector2d(static_cast<double>(sum_x) / m00, static_cast<double>(sum_y) / m00);
    c.bounds = cv::Rect(x_min, y_min, x_max - x_min + 1, y_max - y_min + 1);
  }
  return c;
}

/// The morphological closing of a CV_8UC1 mask by a centred structuring element into closed (same
/// size), computed only around the mask's pixels (bounds: their box, as mask_centroid gives it).
/// The closing is zero farther than the element's radius r from them, and a margin of 3 r keeps
/// the crop's edges out of every window that matters, so closed is cv::morphologyEx's closing of
/// the whole frame at the cost of the object's box.
inline void close_near(const cv::Mat& mask, const cv::Rect& bounds, const cv::Mat& element, cv::Mat& closed) {
  closed.create(mask.size(), CV_8UC1);
  closed.setTo(0);
  if (bounds.empty()) return;
  const int margin = 3 * (std::max(element.cols, element.rows) / 2) + 1;
  const cv::Rect roi =
      cv::Rect(bounds.x - margin, bounds.y - margin, bounds.width + 2 * margin, bounds.height + 2 * margin) & cv::Rect(0, 0, mask.cols, mask.rows);
  cv::Mat region = closed(roi);
  cv::morphologyEx(mask(roi), region, cv::MORPH_CLOSE, element);
}

/// The largest 8-connected component of a binary mask (CV_8UC1, 255 on it); all zeros when the
/// mask is empty. With fill_holes, holes inside it (a logo printed on the object) are filled.
inline cv::Mat largest_component(const cv::Mat& mask, bool fill_holes = true) {
  if (mask.empty() || mask.type() != CV_8UC1)
    throw TrackingError("largest_component: the mask must be a non-empty CV_8UC1 image");
  cv::Mat labels, stats, centroids;
  const int count = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  cv::Mat out = cv::Mat::zeros(mask.size(), CV_8UC1);
  if (count <= 1) return out;
  int best = 1;
  for (int label = 2; label < count; ++label)
    if (stats.at<int>(label, cv::CC_STAT_AREA) > stats.at<int>(best, cv::CC_STAT_AREA)) best = label;
  out.setTo(255, labels == best);
  if (fill_holes) {
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(out.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    cv::drawContours(out, contours, -1, cv::Scalar(255), cv::FILLED);
  }
  return out;
}

/// The default segmenter, no model needed: an HSV colour range, then its largest connected
/// component with holes filled. Throws TrackingError when no pixel of the frame is in range.
class HsvSegmenter {
 public:
  explicit HsvSegmenter(HsvRange range, bool fill_holes = true) : range_(range), fill_holes_(fill_holes) {}

  [[nodiscard]] cv::Mat segment(const cv::Mat& bgr_frame) const {
    cv::Mat mask = largest_component(hsv_in_range(bgr_frame, range_), fill_holes_);
    if (cv::countNonZero(mask) == 0)
      throw TrackingError("HSV segmentation: no pixel of the frame lies in H " + std::to_string(range_.lower[0]) +
                          "-" + std::to_string(range_.upper[0]) + ", S " + std::to_string(range_.lower[1]) + "-" +
                          std::to_string(range_.upper[1]) + ", V " + std::to_string(range_.lower[2]) + "-" +
                          std::to_string(range_.upper[2]));
    return mask;
  }

  [[nodiscard]] const HsvRange& range() const { return range_; }

 private:
  HsvRange range_;
  bool fill_holes_;
};

/// Reads a mask PNG (any bit depth, grey or colour): a pixel is on the object when any channel is
/// non-zero. Throws TrackingError naming the file when it cannot be read, is empty, or its size
/// differs from expected_size (pass cv::Size() to accept any size).
inline cv::Mat read_mask_png(const std::filesystem::path& path, cv::Size expected_size = cv::Size()) {
  if (const std::string problem = input_file_problem(path); !problem.empty()) throw TrackingError("mask file '" + path.string() + "' " + problem);
  const std::string bytes = read_file<TrackingError>(path);
  // A truncated or corrupt PNG is named here, before libpng would print its own line.
  if (const std::string problem = png_problem(bytes); !problem.empty() && bytes.starts_with("\x89PNG"))
    throw TrackingError("mask file '" + path.string() + "': " + problem);
  const cv::Mat image = cv::imdecode(cv::Mat(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data())), cv::IMREAD_UNCHANGED);
  if (image.empty()) throw TrackingError("mask file '" + path.string() + "' is not a readable image");
  cv::Mat single;
  if (image.channels() == 1) {
    single = image;
  } else {
    std::vector<cv::Mat> channels;
    cv::split(image, channels);
    single = channels[0].clone();
    // An alpha channel says where the image is defined, not where the object is.
    const int colour_channels = image.channels() == 4 ? 3 : image.channels();
    for (int c = 1; c < colour_channels; ++c) cv::max(single, channels[c], single);
  }
  cv::Mat mask = single != 0;
  if (expected_size != cv::Size() && mask.size() != expected_size)
    throw TrackingError("mask file '" + path.string() + "' is " + std::to_string(mask.cols) + "x" +
                        std::to_string(mask.rows) + " but the video frames are " +
                        std::to_string(expected_size.width) + "x" + std::to_string(expected_size.height));
  if (cv::countNonZero(mask) == 0) throw TrackingError("mask file '" + path.string() + "' has no pixel set");
  return mask;
}

/// A mask read once from a PNG, served for any frame of its size (the ObjectSegmenter of masks
/// computed elsewhere).
class PngMaskSegmenter {
 public:
  explicit PngMaskSegmenter(std::filesystem::path path) : path_(std::move(path)), mask_(read_mask_png(path_)) {}

  [[nodiscard]] cv::Mat segment(const cv::Mat& bgr_frame) const {
    if (bgr_frame.size() != mask_.size())
      throw TrackingError("mask file '" + path_.string() + "' is " + std::to_string(mask_.cols) + "x" +
                          std::to_string(mask_.rows) + " but the frame is " + std::to_string(bgr_frame.cols) +
                          "x" + std::to_string(bgr_frame.rows));
    return mask_;
  }

 private:
  std::filesystem::path path_;
  cv::Mat mask_;
};

static_assert(ObjectSegmenter<HsvSegmenter>);
static_assert(ObjectSegmenter<PngMaskSegmenter>);

}  // namespace hudor::tracking
