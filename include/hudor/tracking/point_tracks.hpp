#pragma once
// PointTracks: T frames x N points of pixel positions with a T x N visibility mask.
// Pixel coordinates: x to the right, y down, as OpenCV (the centre of the top-left pixel is
// (0, 0)).

#include <cassert>

#include <Eigen/Core>

namespace hudor::tracking {

/// The query grid's side (grid_query_points: grid_size^2 lattice points, those on the mask kept)
/// wherever a tracker starts or restarts by default: the reference uses 50 to 100.
inline constexpr int k_default_grid_size = 50;

// visible(t, n): row t is frame t, contiguous in memory like the positions of frame t, so a pass
// over one frame reads both streams sequentially.
using VisibilityMask = Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

template <class Scalar = float>
struct PointTracks {
  // Column t * num_points + n holds point n in frame t, in pixels.
  Eigen::Matrix<Scalar, 2, Eigen::Dynamic> positions;
  // visible(t, n): point n is seen in frame t. Occluded or lost points keep a position (the last
  // estimate) but are not visible; consumers must honour the mask.
  VisibilityMask visible;

  PointTracks() = default;
  PointTracks(int frames, int points)
      : positions(2, static_cast<Eigen::Index>(frames) * points), visible(frames, points) {
    positions.setZero();
    visible.setConstant(true);
  }

  [[nodiscard]] int num_frames() const { return static_cast<int>(visible.rows()); }
  [[nodiscard]] int num_points() const { return static_cast<int>(visible.cols()); }

  // The 2 x N block of frame t (a view, no copy).
  [[nodiscard]] auto frame(int t) { return positions.middleCols(static_cast<Eigen::Index>(t) * num_points(), num_points()); }
  [[nodiscard]] auto frame(int t) const {
    return positions.middleCols(static_cast<Eigen::Index>(t) * num_points(), num_points());
  }
  [[nodiscard]] auto point(int t, int n) { return positions.col(static_cast<Eigen::Index>(t) * num_points() + n); }
  [[nodiscard]] auto point(int t, int n) const {
    return positions.col(static_cast<Eigen::Index>(t) * num_points() + n);
  }
};

using PointTracksf = PointTracks<float>;
using PointTracksd = PointTracks<double>;

}  // namespace hudor::tracking
