#pragma once
// Synthetic frames with exactly known motion, rendered analytically (no resampling, so the only
// error in a frame is 8-bit rounding): a texture made of random plane waves, moved by any
// similarity, over a static background, with optional occluders.

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

namespace hudor::test {

/// A smooth random texture: a sum of plane waves with wavelengths between 6 and 30 px.
class WaveTexture {
 public:
  WaveTexture(unsigned seed, int waves = 14, double contrast = 1.0) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> angle(0, 2 * M_PI), wavelength(6.0, 30.0), phase(0, 2 * M_PI);
    for (int i = 0; i < waves; ++i) {
      const double a = angle(rng), k = 2 * M_PI / wavelength(rng);
      waves_.push_back({k * std::cos(a), k * std::sin(a), phase(rng), contrast * 110.0 / waves});
    }
  }

  /// Intensity at texture coordinates (u, v), in [18, 238] for contrast 1.
  [[nodiscard]] double operator()(double u, double v) const {
    double value = 128;
    for (const auto& w : waves_) value += w.amplitude * std::sin(w.kx * u + w.ky * v + w.phase);
    return value;
  }

 private:
  struct Wave {
    double kx, ky, phase, amplitude;
  };
  std::vector<Wave> waves_;
};

/// A 2-D similarity about a centre: x = centre + translation + scale * R(angle) * (u - centre).
struct Similarity2 {
  double angle_rad = 0, scale = 1;
  Eigen::Vector2d translation_px = Eigen::Vector2d::Zero();
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();

  [[nodiscard]] Eigen::Vector2d apply(const Eigen::Vector2d& u) const {
    const Eigen::Rotation2Dd r(angle_rad);
    return centre_px + translation_px + scale * (r * (u - centre_px));
  }
  [[nodiscard]] Eigen::Vector2d inverse(const Eigen::Vector2d& x) const {
    const Eigen::Rotation2Dd r(-angle_rad);
    return centre_px + (r * (x - centre_px - translation_px)) / scale;
  }
};

/// Axis-aligned rectangle in pixels [x0, x1) x [y0, y1).
struct Box {
  double x0, y0, x1, y1;
  [[nodiscard]] bool contains(double x, double y) const { return x >= x0 && x < x1 && y >= y0 && y < y1; }
};

/// A whole frame of `texture` moved by `motion` (grey, 8-bit).
inline cv::Mat render_moving_texture(cv::Size size, const WaveTexture& texture, const Similarity2& motion) {
  cv::Mat frame(size, CV_8UC1);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      const Eigen::Vector2d u = motion.inverse({x, y});
      frame.at<unsigned char>(y, x) = cv::saturate_cast<unsigned char>(texture(u.x(), u.y()));
    }
  return frame;
}

/// A rectangular textured object (`object_box` in its first-frame pose) moved by `motion` over a
/// static background texture, with dark occluders on top (grey, 8-bit).
inline cv::Mat render_object_scene(cv::Size size, const WaveTexture& object, const Box& object_box,
                                   const WaveTexture& background, const Similarity2& motion,
                                   const std::vector<Box>& occluders) {
  cv::Mat frame(size, CV_8UC1);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      double value = 0;
      bool occluded = false;
      for (const auto& o : occluders) occluded = occluded || o.contains(x, y);
      if (occluded) {
        value = 12;
      } else {
        const Eigen::Vector2d u = motion.inverse({x, y});
        value = object_box.contains(u.x(), u.y()) ? object(u.x(), u.y()) : background(x, y);
      }
      frame.at<unsigned char>(y, x) = cv::saturate_cast<unsigned char>(value);
    }
  return frame;
}

/// A lattice of points inside a box, `margin_px` from its edges, `step_px` apart (2 x N).
inline Eigen::Matrix2Xf lattice_in(const Box& box, double margin_px, double step_px) {
  std::vector<Eigen::Vector2f> points;
  for (double y = box.y0 + margin_px; y <= box.y1 - margin_px; y += step_px)
    for (double x = box.x0 + margin_px; x <= box.x1 - margin_px; x += step_px)
      points.emplace_back(static_cast<float>(x), static_cast<float>(y));
  Eigen::Matrix2Xf out(2, static_cast<Eigen::Index>(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) out.col(static_cast<Eigen::Index>(i)) = points[i];
  return out;
}

}  // namespace hudor::test
