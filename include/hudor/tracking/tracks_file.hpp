#pragma once
// Precomputed tracks served through the PointTracker concept: tracks made offline by CoTracker or
// any other tracker (read with tracks_io / npy) stand in wherever an online tracker is expected.
// The frame is the index of the frame in the tracks.

#include <filesystem>
#include <string>
#include <utility>

#include <Eigen/Core>

#include <hudor/tracking/point_tracker.hpp>
#include <hudor/tracking/point_tracks.hpp>
#include <hudor/tracking/tracks_io.hpp>
#include <hudor/tracking/error.hpp>

namespace hudor::tracking {

/// Serves precomputed PointTracks frame by frame (a PointTracker whose Frame is a frame index).
class TracksFileTracker {
 public:
  using Frame = int;

  /// Takes the tracks to serve; throws TrackingError when they are empty, their sizes disagree or a
  /// position is not finite (validate_tracks).
  explicit TracksFileTracker(PointTracksf tracks) : tracks_(std::move(tracks)) { validate_tracks(tracks_, "tracks"); }

  /// Reads tracks.npy (float32/float64, (T, N, 2) or CoTracker's (1, T, N, 2)) and the visibility
  /// file beside it when present (tracks.vis.npy; without one every point is visible).
  [[nodiscard]] static TracksFileTracker from_file(const std::filesystem::path& tracks_file) {
    return TracksFileTracker(read_tracks<float>(tracks_file));
  }

  /// Starts at frame `first`. The queries are the file's own: pass them (N columns) to have the
  /// count checked, or an empty 2 x 0 matrix to take the file's.
  void initialize(int first, const Eigen::Ref<const Eigen::Matrix2Xf>& queries_px) {
    if (queries_px.cols() != 0 && queries_px.cols() != tracks_.num_points())
      throw TrackingError("tracks: " + std::to_string(queries_px.cols()) + " query points given but the tracks hold " +
                          std::to_string(tracks_.num_points()));
    seek(first);
  }

  /// Moves to frame t (any order: the tracks are already computed).
  void update(int t) { seek(t); }

  [[nodiscard]] const Eigen::Matrix2Xf& positions() const { return positions_; }
  [[nodiscard]] const Visibility& visible() const { return visible_; }
  [[nodiscard]] int num_points() const { return tracks_.num_points(); }
  [[nodiscard]] int num_frames() const { return tracks_.num_frames(); }

 private:
  void seek(int t) {
    if (t < 0 || t >= tracks_.num_frames())
      throw TrackingError("tracks: frame " + std::to_string(t) + " is outside [0, " +
                          std::to_string(tracks_.num_frames()) + ")");
    positions_ = tracks_.frame(t);
    visible_ = tracks_.visible.row(t).transpose();
  }

  PointTracksf tracks_;
  Eigen::Matrix2Xf positions_;
  Visibility visible_;
};

static_assert(PointTracker<TracksFileTracker>);

}  // namespace hudor::tracking
