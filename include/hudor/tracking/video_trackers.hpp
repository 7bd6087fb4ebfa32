#pragma once
// The trackers a recorded video is tracked with, chosen by name (hudor-track --tracker): plain
// Lucas-Kanade, the rigid-object tracker, or the rigid tracker with re-detection by the object's
// colour prompt once it has lost the object. Each runs offline over the whole video here; the
// learning loop runs its own tracker online, one frame at a time (pipeline/object_observer.hpp).

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <hudor/tracking/error.hpp>
#include <hudor/tracking/lucas_kanade.hpp>
#include <hudor/tracking/mask.hpp>
#include <hudor/tracking/point_tracker.hpp>
#include <hudor/tracking/redetecting_tracker.hpp>
#include <hudor/tracking/rigid_tracker.hpp>

namespace hudor::tracking {

enum class VideoTracker {
  rigid,         ///< RigidObjectTracker: the object's fitted motion carries its occluded points
  lucas_kanade,  ///< LucasKanadeTracker: every point on its own
  redetect       ///< RedetectingObjectTracker: rigid, then the colour prompt searched again once lost
};

/// The trackers' names, in VideoTracker's order (hudor-track --tracker).
[[nodiscard]] inline const std::vector<std::string>& video_tracker_names() {
  static const std::vector<std::string> names{"rigid", "lk", "redetect"};
  return names;
}

/// The tracker named `name`; throws TrackingError naming it otherwise.
[[nodiscard]] inline VideoTracker video_tracker(const std::string& name) {
  const auto& names = video_tracker_names();
  for (std::size_t i = 0; i < names.size(); ++i)
    if (name == names[i]) return static_cast<VideoTracker>(i);
  std::string all;
  for (const std::string& n : names) all += (all.empty() ? "" : ", ") + n;
  throw TrackingError("tracker '" + name + "' is not one of " + all);
}

/// What a video's tracking needs beside the frames and the query points.
struct VideoTrackingOptions {
  VideoTracker tracker = VideoTracker::rigid;
  RigidTrackerOptions rigid{};     ///< rigid and redetect
  std::optional<HsvRange> prompt;  ///< the first frame's colour prompt: redetect needs it
};

/// T x N tracks of the frames (BGR) from queries_px in frames[0]. Throws TrackingError for
/// redetect without a prompt, or when there are no frames.
[[nodiscard]] inline PointTracksf track_video(std::span<const cv::Mat> frames, const Eigen::Ref<const Eigen::Matrix2Xf>& queries_px,
                                              const VideoTrackingOptions& options) {
  switch (options.tracker) {
    case VideoTracker::lucas_kanade: {
      LucasKanadeTracker tracker;
      return track_frames(tracker, frames, queries_px);
    }
    case VideoTracker::redetect: {
      if (!options.prompt) throw TrackingError("the redetect tracker searches for the object with its colour prompt: none given");
      RedetectionOptions redetection;
      redetection.prompt = *options.prompt;
      RedetectingObjectTracker tracker(redetection, options.rigid);
      return track_frames(tracker, frames, queries_px);
    }
    case VideoTracker::rigid: break;
  }
  RigidObjectTracker tracker(options.rigid);
  return track_frames(tracker, frames, queries_px);
}

/// The frames in which no point is visible: the object's position is unknown there.
template <class Scalar>
[[nodiscard]] std::vector<int> unknown_object_frames(const PointTracks<Scalar>& tracks) {
  std::vector<int> out;
  for (int t = 0; t < tracks.num_frames(); ++t)
    if (!tracks.visible.row(t).any()) out.push_back(t);
  return out;
}

}  // namespace hudor::tracking
