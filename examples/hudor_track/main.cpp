// hudor-track: object point tracks from a video, for the object-oriented reward (hudor-reward).
//
//   hudor-track --video FILE (--mask PNG | --hsv H,S,V:H,S,V) [--grid G | --points N] [--rate HZ]
//               [--tracker rigid|lk|redetect] [--motion similarity|homography] [--overlay FILE.mp4]
//               [--contact-sheet FILE.png] [--force] --out tracks.npy
//
// Writes tracks.npy (float32, (T, N, 2), pixels) and tracks.vis.npy (bool, (T, N)). A frame with no
// point visible is one where the object's position is unknown; --tracker redetect (the rigid
// tracker, and the --hsv prompt searched again once it has lost the object) lists them.

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <opencv2/core/utils/logger.hpp>

#include <hudor/core/files.hpp>
#include <hudor/core/app_main.hpp>
#include <hudor/tracking/mask.hpp>
#include <hudor/tracking/overlay.hpp>
#include <hudor/tracking/query_points.hpp>
#include <hudor/tracking/tracks_io.hpp>
#include <hudor/tracking/video.hpp>
#include <hudor/tracking/video_trackers.hpp>

namespace {

using hudor::tracking::TrackingError;

constexpr std::string_view k_usage =
    "usage: hudor-track --video FILE (--mask PNG | --hsv H,S,V:H,S,V) [--grid G | --points N] [--rate HZ]\n"
    "                   [--tracker rigid|lk|redetect] [--motion similarity|homography] [--overlay FILE.mp4]\n"
    "                   [--contact-sheet FILE.png] [--force] --out tracks.npy\n"
    "  --force    replace existing outputs (the tracks pair, the overlay, the contact sheet); never an input\n"
    "  --hsv      object colour range in OpenCV's HSV (H 0-180, S and V 0-255); largest component kept\n"
    "  --grid G   the reference's G x G lattice kept inside the mask (default 100, at most 500)\n"
    "  --points N exactly N points by farthest-point sampling of the mask (at most 10000)\n"
    "  --rate HZ  subsample the video on its timestamps (the paper uses 5; at most 1000)\n"
    "  --tracker  rigid (default: rigid-object motion, occlusion carry-over), lk (plain Lucas-Kanade) or\n"
    "             redetect (rigid, then the --hsv prompt searched again in every frame once the object is\n"
    "             lost: re-detected, or marked unknown, no point visible)\n"
    "  --motion   the rigid tracker's image motion: similarity (default) or homography\n";

struct Request {
  std::filesystem::path video, out;
  std::optional<std::filesystem::path> mask, overlay, contact_sheet;
  std::optional<hudor::tracking::HsvRange> hsv;
  std::optional<int> grid, points;
  double rate_hz = 0;
  hudor::tracking::VideoTrackingOptions tracking;  ///< the tracker, its motion model and the --hsv prompt
};

Request parse(int argc, char** argv) {
  const hudor::Arguments args(argc, argv, {"--video", "--out", "--mask", "--hsv", "--grid", "--points", "--rate", "--overlay", "--contact-sheet", "--motion", "--tracker"}, {"--force"});
  Request a;
  a.video = args.required("--video");
  a.out = args.required("--out");
  if (const auto v = args.get("--mask")) a.mask = std::filesystem::path(*v);
  if (const auto v = args.get("--hsv")) {
    try {
      a.hsv = hudor::tracking::parse_hsv_range(*v);
    } catch (const TrackingError& e) {
      throw hudor::ArgumentError(std::string("--hsv: ") + e.what());
    }
  }
  if (args.has("--grid")) a.grid = args.integer("--grid", 0, 2, hudor::SizeBounds::grid);
  if (args.has("--points")) a.points = args.integer("--points", 0, 1, hudor::SizeBounds::points);
  if (args.has("--rate")) a.rate_hz = args.positive_at_most("--rate", 0, hudor::SizeBounds::rate_hz);
  if (const auto v = args.get("--overlay")) a.overlay = std::filesystem::path(*v);
  if (const auto v = args.get("--contact-sheet")) a.contact_sheet = std::filesystem::path(*v);
  a.tracking.rigid.motion_model = args.choice("--motion", "similarity", {"similarity", "homography"}) == "similarity"
                                     ? hudor::tracking::MotionModel::similarity
                                     : hudor::tracking::MotionModel::homography;
  a.tracking.tracker = hudor::tracking::video_tracker(args.choice("--tracker", "rigid", hudor::tracking::video_tracker_names()));
  a.tracking.prompt = a.hsv;
  if (a.out.extension() != ".npy") throw hudor::ArgumentError("--out '" + a.out.string() + "' must end in .npy");
  if (a.mask.has_value() == a.hsv.has_value()) throw hudor::ArgumentError("give exactly one of --mask and --hsv");
  if (a.grid && a.points) throw hudor::ArgumentError("give at most one of --grid and --points");
  if (a.tracking.tracker == hudor::tracking::VideoTracker::redetect && !a.hsv) throw hudor::ArgumentError("--tracker redetect searches for the object with the --hsv prompt: give --hsv");
  // Every output is checked before the tracking, not after it: writable, of a kind OpenCV writes,
  // none an input or another output, and an existing one replaced only with --force.
  std::vector<std::pair<std::string, std::filesystem::path>> outputs{{"--out", a.out}, {"--out", hudor::tracking::visibility_path(a.out)}};
  if (a.overlay) outputs.emplace_back("--overlay", *a.overlay);
  if (a.contact_sheet) outputs.emplace_back("--contact-sheet", *a.contact_sheet);
  std::vector<std::pair<std::string, std::filesystem::path>> inputs{{"--video", a.video}};
  if (a.mask) inputs.emplace_back("--mask", *a.mask);
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const auto& [flag, path] = outputs[i];
    hudor::check_writable_file<TrackingError>(path, flag);
    for (const auto& [input_flag, input] : inputs) hudor::check_output_not_input<TrackingError>(path, flag, input, input_flag);
    for (std::size_t k = 0; k < i; ++k)
      if (hudor::same_file(path, outputs[k].second))
        throw TrackingError(flag + " '" + path.string() + "' is also the file of " + outputs[k].first + ": give each output its own file");
    std::error_code ec;
    if (!args.has("--force") && std::filesystem::exists(path, ec))
      throw TrackingError(flag + " '" + path.string() + "' exists: pass --force to replace it, or choose another output");
  }
  if (a.overlay) hudor::tracking::check_video_output(*a.overlay, "--overlay");
  if (a.contact_sheet) hudor::tracking::check_image_output(*a.contact_sheet, "--contact-sheet");
  return a;
}

int run(int argc, char** argv) {
  using namespace hudor::tracking;
  const Request a = parse(argc, argv);
  const VideoFrames video = read_video(a.video, a.rate_hz);
  const cv::Mat& first = video.frames.front();
  const cv::Mat mask = a.mask ? read_mask_png(*a.mask, first.size()) : HsvSegmenter(*a.hsv).segment(first);
  const Eigen::Matrix2Xf queries = a.points ? sampled_query_points(mask, *a.points) : grid_query_points(mask, a.grid.value_or(100));
  const std::span<const cv::Mat> frames(video.frames);
  const PointTracksf tracks = track_video(frames, queries, a.tracking);
  write_tracks(a.out, tracks, npy::DType::float32);  // float32 (T, N, 2), and the bool (T, N) visibility beside it
  const double rate_hz = a.rate_hz > 0 ? a.rate_hz : video.native_rate_hz;
  if (a.overlay) write_overlay_video(*a.overlay, frames, tracks, rate_hz);
  if (a.contact_sheet) write_image(*a.contact_sheet, contact_sheet(frames, tracks));
  if (const std::vector<int> unknown = unknown_object_frames(tracks); !unknown.empty()) {
    std::cout << "hudor-track: the object's position is unknown (no point visible) in " << unknown.size() << " frames:";
    for (const int t : unknown) std::cout << ' ' << t;
    std::cout << "\n";
  }
  const auto visible_last = tracks.visible.row(tracks.num_frames() - 1).count();
  std::cout << "hudor-track: " << tracks.num_frames() << " frames at " << rate_hz << " Hz, " << tracks.num_points()
            << " points, " << visible_last << " visible in the last frame -> " << a.out.string() << ", "
            << visibility_path(a.out).string() << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // Our own one-line errors say what went wrong; OpenCV's and FFmpeg's logs would bury them.
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", 0);
  return hudor::run_main("hudor-track", std::string(k_usage), argc, argv, run);
}
