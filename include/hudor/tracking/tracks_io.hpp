#pragma once
// PointTracks to and from .npy: positions (T, N, 2) or CoTracker's (1, T, N, 2), float32 or
// float64; visibility (T, N) or (1, T, N), bool or uint8 (0/1), in a file beside the tracks
// (X.vis.npy for X.npy). Everything read is validated: shapes agree, T and N are positive, every
// position is finite, every visibility value is 0 or 1.

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "hudor/tracking/error.hpp"
#include "hudor/tracking/npy.hpp"
#include "hudor/tracking/point_tracks.hpp"

namespace hudor::tracking {

/// The visibility file that goes with a tracks file: "X.vis.npy" for "X.npy".
[[nodiscard]] inline std::filesystem::path visibility_path(const std::filesystem::path& tracks_file) {
  auto name = tracks_file.filename().string();
  if (name.size() >= 4 && name.ends_with(".npy")) name.resize(name.size() - 4);
  return tracks_file.parent_path() / (name + ".vis.npy");
}

/// Checks that tracks are usable: T >= 1, N >= 1, positions sized 2 x T*N, all positions finite.
/// `what` names the tracks in the message (a file name, "human", ...).
template <class Scalar>
void validate_tracks(const PointTracks<Scalar>& tracks, const std::string& what) {
  const auto frames = tracks.visible.rows(), points = tracks.visible.cols();
  if (frames < 1 || points < 1)
    throw TrackingError(what + ": field 'shape': empty tracks (" + std::to_string(frames) + " frames, " +
                        std::to_string(points) + " points)");
  if (tracks.positions.cols() != frames * points)
    throw TrackingError(what + ": field 'positions': " + std::to_string(tracks.positions.cols()) +
                        " columns, expected T*N = " + std::to_string(frames * points));
  for (Eigen::Index c = 0; c < tracks.positions.cols(); ++c) {
    for (int axis = 0; axis < 2; ++axis) {
      const Scalar v = tracks.positions(axis, c);
      if (!std::isfinite(v))
        throw TrackingError(what + ": field 'positions': frame " + std::to_string(c / points) + ", point " +
                            std::to_string(c % points) + ", " + (axis == 0 ? "x" : "y") + " is " + std::to_string(v));
    }
  }
}

namespace internal {

// (T, N, 2) or (1, T, N, 2) -> {T, N}
inline std::pair<std::int64_t, std::int64_t> positions_shape(const std::filesystem::path& file,
                                                             const std::vector<std::int64_t>& shape) {
  const auto bad = [&](const std::string& why) -> std::pair<std::int64_t, std::int64_t> {
    throw TrackingError(file.string() + ": field 'shape': " + npy::shape_string(shape) + " " + why);
  };
  std::vector<std::int64_t> s = shape;
  if (s.size() == 4) {
    if (s[0] != 1) return bad("has batch size " + std::to_string(s[0]) + ", expected 1");
    s.erase(s.begin());
  }
  if (s.size() != 3) return bad("is not (T, N, 2) or (1, T, N, 2)");
  if (s[2] != 2) return bad("has " + std::to_string(s[2]) + " coordinates per point, expected 2");
  if (s[0] < 1 || s[1] < 1) return bad("is empty (T and N must be at least 1)");
  if (s[0] > std::numeric_limits<int>::max() || s[1] > std::numeric_limits<int>::max() || s[0] * s[1] > (std::int64_t{1} << 31))
    return bad("is too large");
  return {s[0], s[1]};
}

}  // namespace internal

/// Reads tracks and, when given, their visibility file; without one every point is visible.
/// Throws TrackingError naming the file, the field and the value.
template <class Scalar = float>
[[nodiscard]] PointTracks<Scalar> read_tracks(const std::filesystem::path& tracks_file,
                                              const std::optional<std::filesystem::path>& visibility_file) {
  const npy::Array pos = npy::read(tracks_file);
  if (pos.dtype != npy::DType::float32 && pos.dtype != npy::DType::float64)
    throw TrackingError(tracks_file.string() + ": field 'descr': dtype " + std::string(npy::dtype_name(pos.dtype)) +
                        " for positions, expected float32 or float64");
  const auto [frames, points] = internal::positions_shape(tracks_file, pos.shape);
  PointTracks<Scalar> tracks(static_cast<int>(frames), static_cast<int>(points));
  const std::int64_t count = frames * points;
  for (std::int64_t i = 0; i < count; ++i) {
    for (int axis = 0; axis < 2; ++axis) {
      const double v = pos.value(2 * i + axis);
      const auto stored = static_cast<Scalar>(v);
      if (!std::isfinite(v) || !std::isfinite(stored))
        throw TrackingError(tracks_file.string() + ": field 'positions': frame " + std::to_string(i / points) +
                            ", point " + std::to_string(i % points) + ", " + (axis == 0 ? "x" : "y") + " is " +
                            std::to_string(v) + (std::isfinite(v) ? " (out of range)" : ""));
      tracks.positions(axis, i) = stored;
    }
  }
  if (!visibility_file) return tracks;

  const auto& vis_file = *visibility_file;
  const npy::Array vis = npy::read(vis_file);
  if (vis.dtype != npy::DType::boolean && vis.dtype != npy::DType::uint8)
    throw TrackingError(vis_file.string() + ": field 'descr': dtype " + std::string(npy::dtype_name(vis.dtype)) +
                        " for visibility, expected bool or uint8");
  std::vector<std::int64_t> s = vis.shape;
  if (s.size() == 3 && s[0] == 1) s.erase(s.begin());
  if (s.size() != 2 || s[0] != frames || s[1] != points)
    throw TrackingError(vis_file.string() + ": field 'shape': " + npy::shape_string(vis.shape) +
                        " does not match the tracks' (T, N) = (" + std::to_string(frames) + ", " +
                        std::to_string(points) + ") of " + tracks_file.string());
  for (std::int64_t i = 0; i < count; ++i) {
    const unsigned char v = vis.data[static_cast<std::size_t>(i)];
    if (v > 1)
      throw TrackingError(vis_file.string() + ": field 'visibility': frame " + std::to_string(i / points) + ", point " +
                          std::to_string(i % points) + " is " + std::to_string(v) + ", expected 0 or 1");
    tracks.visible(i / points, i % points) = v == 1;
  }
  return tracks;
}

/// Reads tracks and the visibility file beside them (visibility_path) when it exists.
template <class Scalar = float>
[[nodiscard]] PointTracks<Scalar> read_tracks(const std::filesystem::path& tracks_file) {
  const auto vis = visibility_path(tracks_file);
  return read_tracks<Scalar>(tracks_file, std::filesystem::exists(vis) ? std::optional(vis) : std::nullopt);
}

/// Writes positions as (T, N, 2) of `dtype` (float32 or float64) to tracks_file and the visibility
/// as bool (T, N) to visibility_path(tracks_file). Validates the tracks first. Each file is written
/// atomically, the old tracks file removed first: a kill leaves no tracks file or a complete new
/// pair, never new tracks beside an old visibility file.
template <class Scalar>
void write_tracks(const std::filesystem::path& tracks_file, const PointTracks<Scalar>& tracks,
                  npy::DType dtype = npy::DType::float32) {
  validate_tracks(tracks, tracks_file.string());
  const std::int64_t frames = tracks.num_frames(), points = tracks.num_points();
  const std::vector<std::int64_t> shape = {frames, points, 2};
  if (dtype != npy::DType::float32 && dtype != npy::DType::float64)
    throw TrackingError(tracks_file.string() + ": field 'descr': cannot write positions as " +
                        std::string(npy::dtype_name(dtype)) + ", expected float32 or float64");
  std::vector<unsigned char> vis(static_cast<std::size_t>(frames * points));
  for (std::int64_t t = 0; t < frames; ++t)
    for (std::int64_t n = 0; n < points; ++n) vis[static_cast<std::size_t>(t * points + n)] = tracks.visible(t, n) ? 1 : 0;
  check_writable_file<TrackingError>(tracks_file, "tracks file");
  std::error_code ec;
  std::filesystem::remove(tracks_file, ec);
  npy::write(visibility_path(tracks_file), npy::DType::boolean, {frames, points}, vis.data());
  if (dtype == npy::DType::float32) {
    const Eigen::Matrix<float, 2, Eigen::Dynamic> p = tracks.positions.template cast<float>();
    npy::write(tracks_file, dtype, shape, p.data());
  } else {
    const Eigen::Matrix<double, 2, Eigen::Dynamic> p = tracks.positions.template cast<double>();
    npy::write(tracks_file, dtype, shape, p.data());
  }
}

}  // namespace hudor::tracking
