// hudor.reward: the object motion of point tracks, HuDOR's object-oriented reward (dense or the
// last k frames), the episode scale, log-domain Sinkhorn and the Point-OT and Image-OT baselines,
// the weight-free image features. Motions are (T, 3) rows [tx, ty, rot] (the memory of the C++
// 3 x T matrix); tracks are (T, N, 2) positions with (T, N) visibility, or a hudor.tracking.PointTracks.

#include <cstdint>
#include <string>
#include <vector>

#include <pybind11/stl.h>

#include "bindings.hpp"
#include "hudor/python/numpy.hpp"
#include "hudor/python/options.hpp"
#include "hudor/reward/features.hpp"
#include "hudor/reward/object_motion.hpp"
#include "hudor/reward/object_rewards.hpp"
#include "hudor/reward/ot_rewards.hpp"
#include "hudor/reward/sinkhorn.hpp"
#include "hudor/tracking/tracks_io.hpp"

namespace hudor::python {

namespace rw = hudor::reward;
namespace tr = hudor::tracking;

namespace {

using RowMatrixd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using RowMatrixf = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// A (T, 3) motion as the 3 x T matrix it is in memory (a view).
template <class Scalar>
Eigen::Map<const Eigen::Matrix<Scalar, 3, Eigen::Dynamic>> motion_view(const CArray<Scalar>& a) {
  return {a.data(), 3, a.shape(0)};
}

bool is_float32(const py::handle& obj) {
  return py::isinstance<py::array>(obj) && py::reinterpret_borrow<py::array>(obj).dtype().is(py::dtype::of<float>());
}

// object_rewards in the motions' precision.
template <class Scalar>
py::object rewards_in(const py::object& human, const py::object& robot, const rw::RewardOptions& options) {
  const auto h = to_array<Scalar>(human, "object_rewards: human_motion", {-1, 3}, "T");
  const auto r = to_array<Scalar>(robot, "object_rewards: robot_motion", {-1, 3}, "T");
  return vector_to_numpy(rw::object_rewards(motion_view(h), motion_view(r), options));
}

CArray<double> motion_array(const py::handle& obj, const std::string& what) {
  const auto a = to_array<double>(obj, what, {-1, 3}, "T");
  require_finite(a, what);
  return a;
}

template <class Scalar>
py::array_t<Scalar> motion_to_numpy(const rw::ObjectMotion<Scalar>& motion) {
  py::array_t<Scalar> out({static_cast<py::ssize_t>(motion.cols()), py::ssize_t{3}});
  std::copy(motion.data(), motion.data() + motion.size(), out.mutable_data());
  return out;
}

template <class Derived>
py::array_t<typename Derived::Scalar> vector_out(const Eigen::MatrixBase<Derived>& v) {
  return vector_to_numpy(v);
}

// The tracks of an argument: a PointTracks object (used in place) or positions (T, N, 2) with an
// optional visibility (T, N) (copied into a PointTracks, the type the C++ functions take).
template <class F>
auto with_tracks(const py::handle& positions, const py::handle& visible, const std::string& what, F&& f) {
  if (py::isinstance<tr::PointTracksf>(positions)) {
    if (!visible.is_none()) throw py::value_error(what + ": a PointTracks carries its own visibility; pass visible=None");
    return f(positions.cast<const tr::PointTracksf&>());
  }
  const auto array = py::array::ensure(positions);
  if (array && array.dtype().is(py::dtype::of<float>())) return f(tracks_from<float>(positions, visible, what));
  const auto tracks = tracks_from<double>(positions, visible, what);
  return f(tracks);
}

// An image (H, W) or (H, W, 3), any intensity scale, as reward::Image (float pixels, row-major).
rw::Image image_from(const CArray<float>& a, py::ssize_t offset, py::ssize_t h, py::ssize_t w, int channels, rw::ChannelOrder order) {
  rw::Image image;
  image.channels = channels;
  image.order = order;
  image.pixels.resize(h, w * channels);
  std::copy(a.data() + offset, a.data() + offset + h * w * channels, image.pixels.data());
  return image;
}

rw::ChannelOrder order_from(const std::string& order) {
  if (order == "rgb") return rw::ChannelOrder::rgb;
  if (order == "bgr") return rw::ChannelOrder::bgr;
  throw py::value_error("channel order '" + order + "', expected 'rgb' or 'bgr'");
}

template <class Encoder>
py::array_t<float> encode(const Encoder& encoder, const py::object& frames, const std::string& order, const std::string& what) {
  const auto a = to_array<float>(frames, what + ": frames");
  // (T, H, W) grey or (T, H, W, 3) colour.
  if (!((a.ndim() == 3) || (a.ndim() == 4 && a.shape(3) == 3)) || a.shape(0) < 1)
    throw py::value_error(what + ": frames: shape " + shape_string(a) + ", expected (T, H, W) or (T, H, W, 3)");
  const int channels = a.ndim() == 4 ? 3 : 1;
  const py::ssize_t T = a.shape(0), h = a.shape(1), w = a.shape(2);
  std::vector<rw::Image> images;
  for (py::ssize_t t = 0; t < T; ++t) images.push_back(image_from(a, t * h * w * channels, h, w, channels, order_from(order)));
  const Eigen::MatrixXf features = rw::encode_frames(encoder, images);
  py::array_t<float> out({static_cast<py::ssize_t>(features.rows()), static_cast<py::ssize_t>(features.cols())});
  Eigen::Map<RowMatrixf>(out.mutable_data(), features.rows(), features.cols()) = features;
  return out;
}

}  // namespace

void bind_reward(py::module_& m) {
  py::class_<rw::PointSelection> points(m, "PointSelection", "Which tracked points a frame's motion is computed from.");
  def_options(points);
  points.def_readwrite("min_visible_points", &rw::PointSelection::min_visible_points)
      .def_readwrite("use_occluded_estimates", &rw::PointSelection::use_occluded_estimates);
  py::class_<rw::ImageNormalisation> normalisation(m, "ImageNormalisation", "x / width, y / height, the rotation term / divisor.");
  def_options(normalisation);
  normalisation.def_readwrite("width_px", &rw::ImageNormalisation::width_px)
      .def_readwrite("height_px", &rw::ImageNormalisation::height_px)
      .def_readwrite("rotation_divisor", &rw::ImageNormalisation::rotation_divisor);
  py::class_<rw::MotionOptions> motion_options(m, "MotionOptions", "points (PointSelection), normalisation (None: pixels).");
  def_options(motion_options);
  motion_options.def_readwrite("points", &rw::MotionOptions::points).def_readwrite("normalisation", &rw::MotionOptions::normalisation);

  m.def(
      "object_motion",
      [](const py::object& positions, const py::object& visible, const py::object& options, bool hold_unknown) {
        const auto o = options_or_default<rw::MotionOptions>(options);
        return with_tracks(positions, visible, "object_motion", [&](const auto& tracks) {
          return py::object(motion_to_numpy(hold_unknown ? rw::object_motion_holding_unknown(tracks, o) : rw::object_motion(tracks, o)));
        });
      },
      py::arg("positions"), py::arg("visible") = py::none(), py::arg("options") = py::none(), py::arg("hold_unknown") = false,
      "Per-frame object motion (T, 3): [tx, ty] the centroid's translation since frame 0, rot = mean (p_t - c_t) x (p_0 - c_0). "
      "A frame with too few points raises hudor.RewardError, or with hold_unknown takes the last known frame's motion.");
  m.def(
      "unknown_frames",
      [](const py::object& positions, const py::object& visible, const py::object& options) {
        const auto o = options_or_default<rw::MotionOptions>(options);
        return with_tracks(positions, visible, "unknown_frames", [&](const auto& tracks) {
          py::list out;
          for (const rw::UnknownFrame& u : rw::unknown_frames(tracks, o)) out.append(py::make_tuple(u.frame, u.visible_points));
          return out;
        });
      },
      py::arg("positions"), py::arg("visible") = py::none(), py::arg("options") = py::none(),
      "[(frame, points scored in it and frame 0), ...] of every frame whose motion is unknown.");

  py::enum_<rw::Alignment>(m, "Alignment").value("truncate", rw::Alignment::truncate).value("resample", rw::Alignment::resample);
  py::class_<rw::RewardOptions> reward(m, "RewardOptions", "rotation, last_frames (0: dense), alignment, scale, axis_weights.");
  def_options(reward);
  reward.def_readwrite("rotation", &rw::RewardOptions::rotation)
      .def_readwrite("last_frames", &rw::RewardOptions::last_frames)
      .def_readwrite("alignment", &rw::RewardOptions::alignment)
      .def_readwrite("scale", &rw::RewardOptions::scale)
      .def_property(
          "axis_weights", [](const rw::RewardOptions& o) { return vector_to_numpy(o.axis_weights); },
          [](rw::RewardOptions& o, const py::object& v) {
            const auto a = to_array<double>(v, "RewardOptions.axis_weights", {3});
            o.axis_weights = Eigen::Vector3d(a.data()[0], a.data()[1], a.data()[2]);
          });
  m.def(
      "object_rewards",
      [](const py::object& human, const py::object& robot, const py::object& options, const py::kwargs& kwargs) {
        const auto o = options_from<rw::RewardOptions>(options, kwargs);
        return is_float32(human) && is_float32(robot) ? rewards_in<float>(human, robot, o) : rewards_in<double>(human, robot, o);
      },
      py::arg("human_motion"), py::arg("robot_motion"), py::arg("options") = py::none(),
      "Per-frame rewards r_t = -scale |W (T_R^t - T_H^t)| of motions (T, 3): dense, or the last k frames (last_frames); "
      "keyword arguments set RewardOptions fields. float32 motions give float32 rewards (as hudor-reward computes them).");
  m.def(
      "axis_importance_weights",
      [](const py::object& human, bool rotation) {
        return vector_to_numpy(rw::axis_importance_weights(motion_view(motion_array(human, "axis_importance_weights: human_motion")), rotation));
      },
      py::arg("human_motion"), py::arg("rotation") = false,
      "The reference's axis weights 0, 1, 2 by the spread of the human's motion on each compared axis.");
  py::class_<rw::EpisodeRewardScaler>(m, "EpisodeRewardScaler", "The reference's scale: fixed on the first non-zero episode so its total is target_total.")
      .def(py::init<double>(), py::arg("target_total") = -10.0)
      .def(
          "apply",
          [](rw::EpisodeRewardScaler& s, const py::object& rewards) {
            const auto a = to_array<double>(rewards, "EpisodeRewardScaler.apply: rewards", {-1}, "T");
            require_finite(a, "EpisodeRewardScaler.apply: rewards");
            Eigen::VectorXd v = Eigen::Map<const Eigen::VectorXd>(a.data(), a.shape(0));
            s.apply(v);
            return vector_to_numpy(v);
          },
          py::arg("rewards"), "The episode's rewards scaled (a new array).")
      .def_property_readonly("calibrated", &rw::EpisodeRewardScaler::calibrated)
      .def_property_readonly("scale", &rw::EpisodeRewardScaler::scale)
      .def("restore", &rw::EpisodeRewardScaler::restore, py::arg("calibrated"), py::arg("scale"));

  py::enum_<rw::Cost>(m, "Cost").value("cosine", rw::Cost::cosine).value("squared_euclidean", rw::Cost::squared_euclidean);
  py::class_<rw::SinkhornOptions> sinkhorn_options(m, "SinkhornOptions", "epsilon 0.01, 100 iterations, tolerance 1e-9 (POT's ot.sinkhorn).");
  def_options(sinkhorn_options);
  sinkhorn_options.def_readwrite("epsilon", &rw::SinkhornOptions::epsilon)
      .def_readwrite("max_iterations", &rw::SinkhornOptions::max_iterations)
      .def_readwrite("tolerance", &rw::SinkhornOptions::tolerance)
      .def_readwrite("absorb_threshold", &rw::SinkhornOptions::absorb_threshold);
  py::class_<rw::SinkhornResult>(m, "SinkhornResult")
      .def_readonly("iterations", &rw::SinkhornResult::iterations)
      .def_readonly("marginal_error", &rw::SinkhornResult::marginal_error)
      .def_readonly("converged", &rw::SinkhornResult::converged);
  m.def(
      "sinkhorn",
      [](const py::object& a, const py::object& b, const py::object& cost, const py::object& options, const py::kwargs& kwargs) {
        const auto o = options_from<rw::SinkhornOptions>(options, kwargs);
        const auto ma = to_array<double>(a, "sinkhorn: a", {-1}, "n");
        const auto mb = to_array<double>(b, "sinkhorn: b", {-1}, "m");
        const auto c = to_array<double>(cost, "sinkhorn: cost", {-1, -1}, "n, m");
        const Eigen::Map<const Eigen::VectorXd> va(ma.data(), ma.shape(0)), vb(mb.data(), mb.shape(0));
        const Eigen::Map<const RowMatrixd> mc(c.data(), c.shape(0), c.shape(1));
        rw::check_sinkhorn_inputs(va, vb, mc, o);
        py::array_t<double> plan({c.shape(0), c.shape(1)});
        Eigen::Map<RowMatrixd> p(plan.mutable_data(), c.shape(0), c.shape(1));
        rw::SinkhornWorkspace<double> workspace(c.shape(0), c.shape(1));
        const rw::SinkhornResult result = rw::sinkhorn(va, vb, mc, o, workspace, p);
        return py::make_tuple(plan, result);
      },
      py::arg("a"), py::arg("b"), py::arg("cost"), py::arg("options") = py::none(),
      "The entropic transport plan (n, m) between marginals a (n,) and b (m,) under cost (n, m), and a SinkhornResult; "
      "keyword arguments set SinkhornOptions fields.");
  m.def(
      "cost_matrix",
      [](const py::object& x, const py::object& y, rw::Cost cost) {
        const auto mx = to_array<double>(x, "cost_matrix: x", {-1, -1}, "n, d");
        const auto my = to_array<double>(y, "cost_matrix: y", {-1, -1}, "m, d");
        const Eigen::Map<const RowMatrixd> vx(mx.data(), mx.shape(0), mx.shape(1)), vy(my.data(), my.shape(0), my.shape(1));
        rw::check_cost_inputs(vx, vy, cost);
        py::array_t<double> out({mx.shape(0), my.shape(0)});
        rw::cost_matrix(vx, vy, cost, Eigen::Map<RowMatrixd>(out.mutable_data(), mx.shape(0), my.shape(0)));
        return out;
      },
      py::arg("x"), py::arg("y"), py::arg("cost") = rw::Cost::cosine, "The cost (n, m) between the rows of x (n, d) and y (m, d).");

  py::class_<rw::ImageOtOptions> image_ot(m, "ImageOtOptions", "sinkhorn, cost (cosine), scale.");
  def_options(image_ot);
  image_ot.def_readwrite("sinkhorn", &rw::ImageOtOptions::sinkhorn)
      .def_readwrite("cost", &rw::ImageOtOptions::cost)
      .def_readwrite("scale", &rw::ImageOtOptions::scale);
  m.def(
      "image_ot_rewards",
      [](const py::object& robot, const py::object& human, const py::object& options) {
        const auto o = options_or_default<rw::ImageOtOptions>(options);
        const auto r = to_array<double>(robot, "image_ot_rewards: robot_features", {-1, -1}, "T, d");
        const auto h = to_array<double>(human, "image_ot_rewards: human_features", {-1, -1}, "T, d");
        const Eigen::Map<const RowMatrixd> vr(r.data(), r.shape(0), r.shape(1)), vh(h.data(), h.shape(0), h.shape(1));
        return vector_out(rw::image_ot_rewards(vr, vh, o));
      },
      py::arg("robot_features"), py::arg("human_features"), py::arg("options") = py::none(),
      "Image-OT rewards (T_R,): r_i = -scale sum_j P_ij C_ij between per-frame features (T_R, d) and (T_H, d).");
  py::class_<rw::PointOtOptions> point_ot(m, "PointOtOptions", "sinkhorn, normalisation, max_points, points, alignment, last_frames, scale.");
  def_options(point_ot);
  point_ot.def_readwrite("sinkhorn", &rw::PointOtOptions::sinkhorn)
      .def_readwrite("normalisation", &rw::PointOtOptions::normalisation)
      .def_readwrite("max_points", &rw::PointOtOptions::max_points)
      .def_readwrite("points", &rw::PointOtOptions::points)
      .def_readwrite("alignment", &rw::PointOtOptions::alignment)
      .def_readwrite("last_frames", &rw::PointOtOptions::last_frames)
      .def_readwrite("scale", &rw::PointOtOptions::scale);
  m.def(
      "point_ot_rewards",
      [](const py::object& human, const py::object& robot, const py::object& human_visible, const py::object& robot_visible,
         const py::object& options) {
        const auto o = options_or_default<rw::PointOtOptions>(options);
        // Both sets in one precision: the robot's converted to the human's.
        return with_tracks(human, human_visible, "point_ot_rewards: human", [&](const auto& h) {
          using Scalar = typename std::decay_t<decltype(h.positions)>::Scalar;
          const bool object = py::isinstance<tr::PointTracksf>(robot);
          const auto r = tracks_from<Scalar>(object ? py::object(robot.attr("positions")) : robot,
                                             object ? py::object(robot.attr("visible")) : robot_visible, "point_ot_rewards: robot");
          return py::object(vector_out(rw::point_ot_rewards(h, r, o)));
        });
      },
      py::arg("human"), py::arg("robot"), py::arg("human_visible") = py::none(), py::arg("robot_visible") = py::none(),
      py::arg("options") = py::none(),
      "Point-OT rewards: per frame -scale <P, C> between the robot's and the human's (normalised) points, squared Euclidean cost.");

  m.def(
      "hog_features",
      [](const py::object& frames, int size, int cell, int bins, const std::string& order) {
        return encode(rw::HogEncoder{size, cell, bins}, frames, order, "hog_features");
      },
      py::arg("frames"), py::arg("size") = rw::HogEncoder{}.size, py::arg("cell") = rw::HogEncoder{}.cell,
      py::arg("bins") = rw::HogEncoder{}.bins, py::arg("order") = "rgb",
      "HOG descriptors (T, d) of frames (T, H, W) or (T, H, W, 3) resized to size x size (the Image-OT features).");
  m.def(
      "gray_features",
      [](const py::object& frames, int width, int height, const std::string& order) {
        return encode(rw::DownsampledGrayEncoder{width, height}, frames, order, "gray_features");
      },
      py::arg("frames"), py::arg("width") = rw::DownsampledGrayEncoder{}.width, py::arg("height") = rw::DownsampledGrayEncoder{}.height,
      py::arg("order") = "rgb", "Unit-norm grey thumbnails (T, width * height) of frames (T, H, W) or (T, H, W, 3).");
}

}  // namespace hudor::python
