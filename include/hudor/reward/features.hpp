#pragma once
// Per-frame image features for the Image-OT baseline. The paper encodes frames with a pretrained
// ResNet-18; no weights can be loaded here, so the built-in encoders are weight-free stand-ins: a
// downsampled grayscale image and a HOG descriptor (Dalal & Triggs). Any encoder that satisfies
// FeatureExtractor (for example one wrapping a ResNet) plugs into the same reward. Images are
// Eigen arrays, no OpenCV: a cv::Mat's memory maps onto Image::pixels directly.

#include <algorithm>
#include <cmath>
#include <concepts>
#include <iterator>
#include <numbers>
#include <string>

#include <Eigen/Core>

#include "hudor/reward/error.hpp"

namespace hudor::reward {

/// Channel order of a colour image (OpenCV delivers BGR).
enum class ChannelOrder { rgb, bgr };

/// An image: `pixels` is height x (width * channels), channels interleaved along a row (the
/// memory layout of an 8-bit cv::Mat converted to float). Any intensity scale (0-1 or 0-255).
struct Image {
  Eigen::Array<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> pixels;
  int channels = 1;  ///< 1 (grayscale) or 3
  ChannelOrder order = ChannelOrder::rgb;

  [[nodiscard]] int height() const { return static_cast<int>(pixels.rows()); }
  [[nodiscard]] int width() const { return channels > 0 ? static_cast<int>(pixels.cols()) / channels : 0; }
};

/// What the Image-OT reward needs of an encoder: the feature length for an image, and the features.
template <class E>
concept FeatureExtractor = requires(const E& encoder, const Image& image, Eigen::VectorXf& features) {
  { encoder.feature_size(image) } -> std::convertible_to<Eigen::Index>;
  encoder.extract(image, features);
};

/// Checks an image; throws RewardError naming the field and the value.
inline void check_image(const Image& image, const std::string& what = "image") {
  if (image.channels != 1 && image.channels != 3)
    throw RewardError(what + ": field 'channels': " + std::to_string(image.channels) + ", expected 1 or 3");
  if (image.pixels.rows() < 1 || image.pixels.cols() < image.channels || image.pixels.cols() % image.channels != 0)
    throw RewardError(what + ": field 'pixels': " + std::to_string(image.pixels.rows()) + " x " +
                      std::to_string(image.pixels.cols()) + " does not hold " + std::to_string(image.channels) +
                      "-channel pixels");
  if (!image.pixels.allFinite()) throw RewardError(what + ": field 'pixels': holds a non-finite value");
}

/// Luma (ITU-R BT.601) of an image as height x width.
[[nodiscard]] inline Eigen::ArrayXXf grayscale(const Image& image) {
  const int h = image.height(), w = image.width();
  if (image.channels == 1) return image.pixels;
  const int r = image.order == ChannelOrder::rgb ? 0 : 2, b = 2 - r;
  Eigen::ArrayXXf gray(h, w);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      gray(y, x) = 0.299f * image.pixels(y, 3 * x + r) + 0.587f * image.pixels(y, 3 * x + 1) +
                   0.114f * image.pixels(y, 3 * x + b);
  return gray;
}

/// Area-averaged resize: output pixel (i, j) is the mean of the input over the rectangle it covers,
/// with fractional weights at the edges (OpenCV's INTER_AREA).
[[nodiscard]] inline Eigen::ArrayXXf area_resize(const Eigen::ArrayXXf& in, int out_height, int out_width) {
  const auto weights = [](int in_size, int out_size) {
    // weights(o, i): the share of input pixel i inside output pixel o, rows summing to 1.
    Eigen::MatrixXf m = Eigen::MatrixXf::Zero(out_size, in_size);
    const double scale = static_cast<double>(in_size) / out_size;
    for (int o = 0; o < out_size; ++o) {
      const double lo = o * scale, hi = (o + 1) * scale;
      for (int i = static_cast<int>(std::floor(lo)); i < std::min(in_size, static_cast<int>(std::ceil(hi))); ++i)
        m(o, i) = static_cast<float>((std::min(hi, i + 1.0) - std::max(lo, static_cast<double>(i))) / scale);
    }
    return m;
  };
  return (weights(static_cast<int>(in.rows()), out_height) * in.matrix() *
          weights(static_cast<int>(in.cols()), out_width).transpose())
      .array();
}

/// The image as a tiny grayscale thumbnail (height x width, area-averaged), row by row, scaled to
/// unit norm (a black image gives zeros, which the cosine cost refuses).
struct DownsampledGrayEncoder {
  int width = 16;
  int height = 16;

  [[nodiscard]] Eigen::Index feature_size(const Image&) const { return static_cast<Eigen::Index>(width) * height; }
  void extract(const Image& image, Eigen::VectorXf& features) const {
    const Eigen::ArrayXXf small = area_resize(grayscale(image), height, width);
    features.resize(feature_size(image));
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) features(y * width + x) = small(y, x);
    const float norm = features.norm();
    if (norm > 0) features /= norm;
  }
};

/// HOG descriptor of the image resized to size x size: unsigned gradient orientations in `bins`
/// bins over 0-180 degrees (centred at (k + 1/2) 180 / bins, votes split linearly between the two
/// nearest), cell x cell pixel cells, 2 x 2-cell blocks at a one-cell stride, L2-Hys normalised
/// (clipped at 0.2). Defaults: 64 x 64, 8 px cells, 9 bins, 7 x 7 blocks: 1764 values.
struct HogEncoder {
  int size = 64;
  int cell = 8;
  int bins = 9;

  [[nodiscard]] Eigen::Index feature_size(const Image&) const {
    const int blocks = size / cell - 1;
    return static_cast<Eigen::Index>(blocks) * blocks * 4 * bins;
  }
  void extract(const Image& image, Eigen::VectorXf& features) const {
    const int cells = cell > 0 ? size / cell : 0;
    if (cells < 2 || bins < 1)
      throw RewardError("HogEncoder: field 'size': " + std::to_string(size) + " px with " + std::to_string(cell) +
                        " px cells and " + std::to_string(bins) + " bins gives no 2 x 2-cell block");
    const Eigen::ArrayXXf g = area_resize(grayscale(image), size, size);
    Eigen::ArrayXXf hist = Eigen::ArrayXXf::Zero(cells * cells, bins);
    const float bin_width = 180.0f / static_cast<float>(bins);
    for (int y = 0; y < cells * cell; ++y) {
      for (int x = 0; x < cells * cell; ++x) {
        // Central differences, one-sided at the border.
        const float gx = g(y, std::min(x + 1, size - 1)) - g(y, std::max(x - 1, 0));
        const float gy = g(std::min(y + 1, size - 1), x) - g(std::max(y - 1, 0), x);
        const float magnitude = std::sqrt(gx * gx + gy * gy);
        if (magnitude == 0) continue;
        float angle = std::atan2(gy, gx) * static_cast<float>(180.0 / std::numbers::pi);
        if (angle < 0) angle += 180.0f;
        if (angle >= 180.0f) angle -= 180.0f;
        const float position = angle / bin_width - 0.5f;  // in bin-centre units
        const int lower = static_cast<int>(std::floor(position));
        const float upper_share = position - static_cast<float>(lower);
        const int c = (y / cell) * cells + x / cell;
        hist(c, (lower + bins) % bins) += magnitude * (1.0f - upper_share);
        hist(c, (lower + 1) % bins) += magnitude * upper_share;
      }
    }
    features.resize(feature_size(image));
    const int blocks = cells - 1;
    Eigen::VectorXf block(4 * bins);
    for (int by = 0; by < blocks; ++by) {
      for (int bx = 0; bx < blocks; ++bx) {
        for (int k = 0; k < 4; ++k)
          block.segment(k * bins, bins) = hist.row((by + k / 2) * cells + bx + k % 2).matrix().transpose();
        block /= std::sqrt(block.squaredNorm() + 1e-6f);
        block = block.cwiseMin(0.2f);
        block /= std::sqrt(block.squaredNorm() + 1e-6f);
        features.segment((by * blocks + bx) * 4 * bins, 4 * bins) = block;
      }
    }
  }
};

static_assert(FeatureExtractor<DownsampledGrayEncoder>);
static_assert(FeatureExtractor<HogEncoder>);

/// Features of a sequence of frames, one row per frame (the input of image_ot_rewards).
template <FeatureExtractor Encoder, class Range>
[[nodiscard]] Eigen::MatrixXf encode_frames(const Encoder& encoder, const Range& frames) {
  Eigen::MatrixXf features;
  Eigen::VectorXf f;
  Eigen::Index row = 0;
  for (const Image& image : frames) {
    check_image(image, "frame " + std::to_string(row));
    encoder.extract(image, f);
    if (row == 0) features.resize(static_cast<Eigen::Index>(std::distance(std::begin(frames), std::end(frames))), f.size());
    if (f.size() != features.cols())
      throw RewardError("frame " + std::to_string(row) + ": field 'features': " + std::to_string(f.size()) +
                        " values, the first frame gave " + std::to_string(features.cols()));
    features.row(row++) = f.transpose();
  }
  return features;
}

}  // namespace hudor::reward
