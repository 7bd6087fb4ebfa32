#pragma once
// PointTracker: what every tracker offers, online, one frame at a time (the environment tracks
// each rollout as it runs, at 5 Hz). A tracker is initialised on a first frame with query points,
// then updated with each next frame; after each call it exposes the current positions (pixels,
// 2 x N) and visibility (N). Lost or occluded points keep a position (the last estimate) but are
// not visible. The frame type is the tracker's own: an image for the OpenCV trackers, a frame
// index for precomputed tracks, a simulator state for an oracle.

#include <concepts>
#include <span>

#include <Eigen/Core>

#include <hudor/tracking/point_tracks.hpp>
#include <hudor/tracking/error.hpp>

namespace hudor::tracking {

/// Per-point visibility of the current frame.
using Visibility = Eigen::Array<bool, Eigen::Dynamic, 1>;

template <class T>
concept PointTracker = requires { typename T::Frame; } &&
    requires(T& tracker, const T& const_tracker, const typename T::Frame& frame, const Eigen::Matrix2Xf& queries_px) {
      tracker.initialize(frame, queries_px);
      tracker.update(frame);
      { const_tracker.positions() } -> std::convertible_to<const Eigen::Matrix2Xf&>;
      { const_tracker.visible() } -> std::convertible_to<const Visibility&>;
      { const_tracker.num_points() } -> std::convertible_to<int>;
    };

/// Runs a tracker over a sequence of frames from the query points in frames[0]: T x N tracks.
template <PointTracker Tracker>
PointTracksf track_frames(Tracker& tracker, std::span<const typename Tracker::Frame> frames,
                          const Eigen::Ref<const Eigen::Matrix2Xf>& queries_px) {
  if (frames.empty()) throw TrackingError("track_frames: no frames to track");
  tracker.initialize(frames[0], queries_px);
  PointTracksf tracks(static_cast<int>(frames.size()), tracker.num_points());
  for (std::size_t t = 0; t < frames.size(); ++t) {
    if (t > 0) tracker.update(frames[t]);
    tracks.frame(static_cast<int>(t)) = tracker.positions();
    tracks.visible.row(static_cast<Eigen::Index>(t)) = tracker.visible().transpose();
  }
  return tracks;
}

}  // namespace hudor::tracking
