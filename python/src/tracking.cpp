// hudor.tracking: .npy tracks (CoTracker layouts), object masks from an HSV range or a PNG, query
// points, the rigid-object tracker over numpy frames, videos read into numpy.
//
// Frames are (H, W, 3) uint8 in OpenCV's BGR order (what read_video gives), wrapped as cv::Mat
// without a copy; masks (H, W) uint8, 255 on the object; points (N, 2) float32 pixels, x right,
// y down; tracks (T, N, 2) with visibility (T, N) bool.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "bindings.hpp"
#include "hudor/python/numpy.hpp"
#include "hudor/python/options.hpp"
#include "hudor/tracking/mask.hpp"
#include "hudor/tracking/point_tracker.hpp"
#include "hudor/tracking/query_points.hpp"
#include "hudor/tracking/rigid_tracker.hpp"
#include "hudor/tracking/tracks_io.hpp"
#include "hudor/tracking/video.hpp"

namespace hudor::python {

namespace tr = hudor::tracking;

namespace {

// An (H, W, 3) uint8 BGR frame as a cv::Mat over the array's memory (the array must outlive it).
cv::Mat frame_view(const CArray<std::uint8_t>& a, const std::string& what) {
  if (a.ndim() != 3 || a.shape(2) != 3 || a.shape(0) < 1 || a.shape(1) < 1)
    throw py::value_error(what + ": shape " + shape_string(a) + ", expected (H, W, 3) uint8 BGR");
  return {static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1)), CV_8UC3, const_cast<std::uint8_t*>(a.data())};
}

cv::Mat mask_view(const CArray<std::uint8_t>& a, const std::string& what) {
  if (a.ndim() != 2 || a.shape(0) < 1 || a.shape(1) < 1)
    throw py::value_error(what + ": shape " + shape_string(a) + ", expected (H, W) uint8 (non-zero on the object)");
  return {static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1)), CV_8UC1, const_cast<std::uint8_t*>(a.data())};
}

py::array_t<std::uint8_t> mask_to_numpy(const cv::Mat& mask) {
  cv::Mat m = mask.isContinuous() ? mask : mask.clone();
  py::array_t<std::uint8_t> out({static_cast<py::ssize_t>(m.rows), static_cast<py::ssize_t>(m.cols)});
  std::copy(m.data, m.data + m.total(), out.mutable_data());
  return out;
}

// (N, 2) float32 points -> 2 x N, which has the same memory.
Eigen::Matrix2Xf points_from(const py::handle& obj, const std::string& what) {
  const auto a = to_array<float>(obj, what, {-1, 2});
  require_finite(a, what);
  return Eigen::Map<const Eigen::Matrix2Xf>(a.data(), 2, a.shape(0));
}

py::array_t<float> points_to(const Eigen::Matrix2Xf& p) {
  py::array_t<float> out({static_cast<py::ssize_t>(p.cols()), py::ssize_t{2}});
  std::copy(p.data(), p.data() + p.size(), out.mutable_data());
  return out;
}

// Tracks handed to Python without a copy: the arrays view a heap PointTracks that a capsule owns.
template <class Scalar>
py::tuple tracks_to_numpy(tr::PointTracks<Scalar>&& tracks) {
  auto* owned = new tr::PointTracks<Scalar>(std::move(tracks));
  const py::capsule owner(owned, [](void* p) { delete static_cast<tr::PointTracks<Scalar>*>(p); });
  const auto T = static_cast<py::ssize_t>(owned->num_frames()), N = static_cast<py::ssize_t>(owned->num_points());
  py::array_t<Scalar> positions({T, N, py::ssize_t{2}}, owned->positions.data(), owner);
  py::array_t<bool> visible({T, N}, owned->visible.data(), owner);
  return py::make_tuple(positions, visible);
}

tr::HsvRange hsv_from(const py::handle& obj) {
  if (py::isinstance<py::str>(obj)) return tr::parse_hsv_range(obj.cast<std::string>());
  const auto a = to_array<int>(obj, "hsv", {2, 3});
  const std::string text = std::to_string(a.at(0, 0)) + "," + std::to_string(a.at(0, 1)) + "," + std::to_string(a.at(0, 2)) + ":" +
                           std::to_string(a.at(1, 0)) + "," + std::to_string(a.at(1, 1)) + "," + std::to_string(a.at(1, 2));
  return tr::parse_hsv_range(text);  // one set of range checks, the parser's
}

const char* status_name(tr::RigidTrackStatus s) { return s == tr::RigidTrackStatus::tracking ? "tracking" : "too_few_points"; }

}  // namespace

// Positions (T, N, 2) and optional visibility (T, N) as PointTracks (every point visible without).
template <class Scalar>
tr::PointTracks<Scalar> tracks_from(const py::handle& positions, const py::handle& visible, const std::string& what) {
  const auto p = to_array<Scalar>(positions, what + ": positions", {-1, -1, 2}, "T, N");
  require_finite(p, what + ": positions");
  const auto T = static_cast<int>(p.shape(0)), N = static_cast<int>(p.shape(1));
  tr::PointTracks<Scalar> tracks(T, N);
  std::copy(p.data(), p.data() + p.size(), tracks.positions.data());
  if (!visible.is_none()) {
    const auto v = to_array<bool>(visible, what + ": visible", {p.shape(0), p.shape(1)});
    std::copy(v.data(), v.data() + v.size(), tracks.visible.data());
  }
  return tracks;
}

template tr::PointTracks<float> tracks_from<float>(const py::handle&, const py::handle&, const std::string&);
template tr::PointTracks<double> tracks_from<double>(const py::handle&, const py::handle&, const std::string&);

void bind_tracking(py::module_& m) {
  py::class_<tr::PointTracksf>(m, "PointTracks",
                               "T frames x N points (float32 px) with visibility, held in C++: the reward functions read it in place.")
      .def(py::init([](const py::object& positions, const py::object& visible) { return tracks_from<float>(positions, visible, "PointTracks"); }),
           py::arg("positions"), py::arg("visible") = py::none())
      .def_property_readonly("positions",
                             [](const py::object& self) {
                               const auto& t = self.cast<const tr::PointTracksf&>();
                               return py::array_t<float>({static_cast<py::ssize_t>(t.num_frames()), static_cast<py::ssize_t>(t.num_points()), py::ssize_t{2}},
                                                         t.positions.data(), self);
                             },
                             "(T, N, 2) float32, a view of the C++ buffer.")
      .def_property_readonly("visible",
                             [](const py::object& self) {
                               const auto& t = self.cast<const tr::PointTracksf&>();
                               return py::array_t<bool>({static_cast<py::ssize_t>(t.num_frames()), static_cast<py::ssize_t>(t.num_points())},
                                                        t.visible.data(), self);
                             },
                             "(T, N) bool, a view of the C++ buffer.")
      .def_property_readonly("num_frames", &tr::PointTracksf::num_frames)
      .def_property_readonly("num_points", &tr::PointTracksf::num_points);
  m.def(
      "read_tracks",
      [](const std::filesystem::path& file, const py::object& visibility, const std::string& dtype) -> py::tuple {
        std::optional<std::filesystem::path> vis;
        if (!visibility.is_none()) vis = visibility.cast<std::filesystem::path>();
        else if (std::filesystem::exists(tr::visibility_path(file))) vis = tr::visibility_path(file);
        if (dtype == "float32") return tracks_to_numpy(tr::read_tracks<float>(file, vis));
        if (dtype == "float64") return tracks_to_numpy(tr::read_tracks<double>(file, vis));
        throw py::value_error("read_tracks: dtype '" + dtype + "', expected 'float32' or 'float64'");
      },
      py::arg("path"), py::arg("visibility") = py::none(), py::arg("dtype") = "float32",
      "(positions (T, N, 2), visible (T, N) bool) from a .npy of (T, N, 2) or CoTracker's (1, T, N, 2) and its visibility file "
      "(default: X.vis.npy beside X.npy when it exists, else every point visible).");
  m.def(
      "write_tracks",
      [](const std::filesystem::path& file, const py::object& positions, const py::object& visible, const std::string& dtype) {
        if (dtype != "float32" && dtype != "float64")
          throw py::value_error("write_tracks: dtype '" + dtype + "', expected 'float32' or 'float64'");
        const auto tracks = tracks_from<double>(positions, visible, "write_tracks");
        tr::write_tracks(file, tracks, dtype == "float32" ? tr::npy::DType::float32 : tr::npy::DType::float64);
      },
      py::arg("path"), py::arg("positions"), py::arg("visible") = py::none(), py::arg("dtype") = "float32",
      "Writes positions (T, N, 2) to path and the visibility (T, N) to its X.vis.npy, each atomically.");
  m.def("visibility_path", &tr::visibility_path, py::arg("tracks_path"), "X.vis.npy for X.npy.");

  m.def(
      "mask_from_hsv",
      [](const py::object& frame, const py::object& hsv, bool fill_holes) {
        const auto f = to_array<std::uint8_t>(frame, "mask_from_hsv: frame");
        return mask_to_numpy(tr::HsvSegmenter(hsv_from(hsv), fill_holes).segment(frame_view(f, "mask_from_hsv: frame")));
      },
      py::arg("frame"), py::arg("hsv"), py::arg("fill_holes") = true,
      "The largest connected component of a BGR frame's pixels in an HSV range ('H,S,V:H,S,V' or [[h, s, v], [h, s, v]], "
      "OpenCV's ranges), holes filled: (H, W) uint8, 255 on the object.");
  m.def(
      "read_mask_png", [](const std::filesystem::path& file) { return mask_to_numpy(tr::read_mask_png(file)); }, py::arg("path"),
      "A mask PNG (a pixel is on the object when any colour channel is non-zero): (H, W) uint8, 255 on the object.");
  m.def(
      "grid_query_points",
      [](const py::object& mask, int grid_size) {
        const auto a = to_array<std::uint8_t>(mask, "grid_query_points: mask");
        return points_to(tr::grid_query_points(mask_view(a, "grid_query_points: mask"), grid_size));
      },
      py::arg("mask"), py::arg("grid_size"), "The reference's grid_size^2 lattice (CoTracker's) kept where the mask is set: (N, 2).");
  m.def(
      "sampled_query_points",
      [](const py::object& mask, int n) {
        const auto a = to_array<std::uint8_t>(mask, "sampled_query_points: mask");
        return points_to(tr::sampled_query_points(mask_view(a, "sampled_query_points: mask"), n));
      },
      py::arg("mask"), py::arg("n"), "Exactly n points spread over the mask by farthest-point sampling: (n, 2).");

  py::class_<tr::LucasKanadeOptions> lk(m, "LucasKanadeOptions", "Pyramidal Lucas-Kanade with the forward-backward and patch checks.");
  def_options(lk);
  lk.def_readwrite("window_px", &tr::LucasKanadeOptions::window_px)
      .def_readwrite("pyramid_levels", &tr::LucasKanadeOptions::pyramid_levels)
      .def_readwrite("max_iterations", &tr::LucasKanadeOptions::max_iterations)
      .def_readwrite("epsilon_px", &tr::LucasKanadeOptions::epsilon_px)
      .def_readwrite("min_eigen_threshold", &tr::LucasKanadeOptions::min_eigen_threshold)
      .def_readwrite("forward_backward_limit_px", &tr::LucasKanadeOptions::forward_backward_limit_px)
      .def_readwrite("patch_px", &tr::LucasKanadeOptions::patch_px)
      .def_readwrite("min_patch_correlation", &tr::LucasKanadeOptions::min_patch_correlation)
      .def_readwrite("flat_patch_std", &tr::LucasKanadeOptions::flat_patch_std)
      .def_readwrite("max_patch_difference", &tr::LucasKanadeOptions::max_patch_difference);
  py::enum_<tr::MotionModel>(m, "MotionModel").value("similarity", tr::MotionModel::similarity).value("homography", tr::MotionModel::homography);
  py::class_<tr::RigidTrackerOptions> rigid_options(m, "RigidTrackerOptions", "Settings of RigidObjectTracker.");
  def_options(rigid_options);
  rigid_options.def_readwrite("lucas_kanade", &tr::RigidTrackerOptions::lucas_kanade)
      .def_readwrite("motion_model", &tr::RigidTrackerOptions::motion_model)
      .def_readwrite("window_frames", &tr::RigidTrackerOptions::window_frames)
      .def_readwrite("ransac_threshold_px", &tr::RigidTrackerOptions::ransac_threshold_px)
      .def_readwrite("min_points", &tr::RigidTrackerOptions::min_points)
      .def_readwrite("reacquire_limit_px", &tr::RigidTrackerOptions::reacquire_limit_px)
      .def_readwrite("search_radius_px", &tr::RigidTrackerOptions::search_radius_px)
      .def_readwrite("min_reacquire_correlation", &tr::RigidTrackerOptions::min_reacquire_correlation);

  py::class_<tr::RigidObjectTracker>(m, "RigidObjectTracker",
                                     "A rigid object's points tracked online under occlusion (tracking/rigid_tracker.hpp).")
      .def(py::init([](const py::object& options, const py::kwargs& kwargs) {
             return tr::RigidObjectTracker(options_from<tr::RigidTrackerOptions>(options, kwargs));
           }),
           py::arg("options") = py::none())
      .def(
          "initialize",
          [](tr::RigidObjectTracker& t, const py::object& frame, const py::object& queries) {
            const auto f = to_array<std::uint8_t>(frame, "RigidObjectTracker.initialize: frame");
            t.initialize(frame_view(f, "RigidObjectTracker.initialize: frame"), points_from(queries, "RigidObjectTracker.initialize: queries"));
          },
          py::arg("frame"), py::arg("queries"), "Starts on a first BGR frame from query points (N, 2), all visible.")
      .def(
          "update",
          [](tr::RigidObjectTracker& t, const py::object& frame) {
            if (t.num_points() == 0) throw py::value_error("RigidObjectTracker.update: call initialize first");
            const auto f = to_array<std::uint8_t>(frame, "RigidObjectTracker.update: frame");
            t.update(frame_view(f, "RigidObjectTracker.update: frame"));
          },
          py::arg("frame"), "Tracks the object into the next frame.")
      .def_property_readonly("positions", [](const tr::RigidObjectTracker& t) { return points_to(t.positions()); })
      .def_property_readonly("visible",
                             [](const tr::RigidObjectTracker& t) {
                               py::array_t<bool> v(static_cast<py::ssize_t>(t.visible().size()));
                               std::copy(t.visible().data(), t.visible().data() + t.visible().size(), v.mutable_data());
                               return v;
                             })
      .def_property_readonly("status", [](const tr::RigidObjectTracker& t) { return status_name(t.status()); })
      .def_property_readonly("motion",
                             [](const tr::RigidObjectTracker& t) {
                               py::array_t<double> a({3, 3});
                               for (int r = 0; r < 3; ++r)
                                 for (int c = 0; c < 3; ++c) a.mutable_data()[3 * r + c] = t.motion()(r, c);
                               return a;
                             })
      .def_property_readonly("num_points", &tr::RigidObjectTracker::num_points)
      .def_property_readonly("options", &tr::RigidObjectTracker::options);

  m.def(
      "track_frames",
      [](const py::object& frames, const py::object& queries, const py::object& options) {
        const auto f = to_array<std::uint8_t>(frames, "track_frames: frames");
        if (f.ndim() != 4 || f.shape(3) != 3 || f.shape(0) < 1)
          throw py::value_error("track_frames: frames: shape " + shape_string(f) + ", expected (T, H, W, 3) uint8 BGR");
        const Eigen::Matrix2Xf q = points_from(queries, "track_frames: queries");
        std::vector<cv::Mat> views;
        const py::ssize_t stride = f.shape(1) * f.shape(2) * 3;
        for (py::ssize_t t = 0; t < f.shape(0); ++t)
          views.emplace_back(static_cast<int>(f.shape(1)), static_cast<int>(f.shape(2)), CV_8UC3, const_cast<std::uint8_t*>(f.data() + t * stride));
        tr::RigidObjectTracker tracker(options_or_default<tr::RigidTrackerOptions>(options));
        tr::PointTracksf tracks;
        {
          py::gil_scoped_release no_gil;
          tracks = tr::track_frames(tracker, std::span<const cv::Mat>(views), q);
        }
        return tracks_to_numpy(std::move(tracks));
      },
      py::arg("frames"), py::arg("queries"), py::arg("options") = py::none(),
      "The rigid tracker over frames (T, H, W, 3) uint8 BGR from queries (N, 2) in frame 0: (positions (T, N, 2), visible (T, N)).");
  m.def(
      "read_video",
      [](const std::filesystem::path& file, double rate_hz) {
        tr::VideoFrames video;
        {
          py::gil_scoped_release no_gil;
          video = tr::read_video(file, rate_hz);
        }
        const cv::Mat& first = video.frames.front();
        const auto T = static_cast<py::ssize_t>(video.frames.size());
        py::array_t<std::uint8_t> frames({T, static_cast<py::ssize_t>(first.rows), static_cast<py::ssize_t>(first.cols), py::ssize_t{3}});
        const std::size_t bytes = first.total() * 3;
        for (py::ssize_t t = 0; t < T; ++t) {
          const cv::Mat& frame = video.frames[static_cast<std::size_t>(t)];
          if (frame.size() != first.size())
            throw py::value_error("read_video: " + file.string() + ": frame " + std::to_string(t) + " changes the frame size");
          const cv::Mat c = frame.isContinuous() ? frame : frame.clone();
          std::copy(c.data, c.data + bytes, frames.mutable_data() + t * static_cast<py::ssize_t>(bytes));
        }
        py::array_t<double> times(T);
        std::copy(video.timestamps_s.begin(), video.timestamps_s.end(), times.mutable_data());
        return py::make_tuple(frames, times);
      },
      py::arg("path"), py::arg("rate_hz") = 0.0,
      "(frames (T, H, W, 3) uint8 BGR, timestamps_s (T,)) of a video; rate_hz > 0 keeps the first frame at or after each 1/rate_hz.");
}

}  // namespace hudor::python
