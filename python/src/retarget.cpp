// hudor.ik's and hudor.retarget's shared types (every robot model's solvers and retargeting use
// them) and hudor.collision's table: demonstrations, calibrations, alignment, the IK result.

#include <cstdint>
#include <string>
#include <vector>

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "bindings.hpp"
#include "hudor/collision/table.hpp"
#include "hudor/python/numpy.hpp"
#include "hudor/python/options.hpp"
#include "hudor/python/robot.hpp"
#include "hudor/retarget/alignment.hpp"
#include "hudor/retarget/calibration.hpp"
#include "hudor/retarget/demonstration.hpp"
#include "hudor/retarget/ik_demonstration.hpp"
#include "hudor/retarget/table_clearance_ik.hpp"

namespace hudor::python {

namespace rt = hudor::retarget;

namespace {

// (K,) times from a 1-D array, finite.
std::vector<double> times_from(const py::handle& obj, const std::string& what) {
  const auto a = to_array<double>(obj, what, {-1}, "K");
  require_finite(a, what);
  return {a.data(), a.data() + a.shape(0)};
}

py::array_t<double> times_to(const std::vector<double>& t) {
  py::array_t<double> a(static_cast<py::ssize_t>(t.size()));
  std::copy(t.begin(), t.end(), a.mutable_data());
  return a;
}

py::array_t<double> poses_to(const std::vector<Eigen::Isometry3d>& poses) {
  py::array_t<double> a({static_cast<py::ssize_t>(poses.size()), py::ssize_t{4}, py::ssize_t{4}});
  for (std::size_t k = 0; k < poses.size(); ++k)
    Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(a.mutable_data() + 16 * k) = poses[k].matrix();
  return a;
}

std::vector<Eigen::Isometry3d> poses_from(const py::handle& obj, const std::string& what) {
  const auto a = to_array<double>(obj, what, {-1, 4, 4}, "K");
  std::vector<Eigen::Isometry3d> out;
  for (py::ssize_t k = 0; k < a.shape(0); ++k)
    out.push_back(pose_from_row_major(a.data() + 16 * k, what + "[" + std::to_string(k) + "]"));
  return out;
}

// (K, 4, 3) fingertips from the 12 x K matrix (rows 3f..3f+2 fingertip f).
py::array_t<double> fingertips_to(const Eigen::Matrix<double, 3 * rt::k_num_fingertips, Eigen::Dynamic>& m) {
  py::array_t<double> a({static_cast<py::ssize_t>(m.cols()), py::ssize_t{rt::k_num_fingertips}, py::ssize_t{3}});
  std::copy(m.data(), m.data() + m.size(), a.mutable_data());
  return a;
}

Eigen::Matrix<double, 3 * rt::k_num_fingertips, Eigen::Dynamic> fingertips_from(const py::handle& obj, const std::string& what) {
  const auto a = to_array<double>(obj, what, {-1, rt::k_num_fingertips, 3}, "K");
  require_finite(a, what);
  return Eigen::Map<const Eigen::Matrix<double, 3 * rt::k_num_fingertips, Eigen::Dynamic>>(a.data(), 3 * rt::k_num_fingertips, a.shape(0));
}

}  // namespace

void bind_ik_types(py::module_& ik) {
  py::class_<IkSolution>(ik, "IkResult",
                         "An IK solve: q, status (converged, max_iterations, stalled, unreachable), residual_m (the largest tip "
                         "error), orientation_residual_rad, clearance_m, iterations, restarts; arrays of M for a batch.")
      .def_readonly("q", &IkSolution::q)
      .def_readonly("status", &IkSolution::status)
      .def_readonly("residual_m", &IkSolution::residual_m)
      .def_readonly("orientation_residual_rad", &IkSolution::orientation_residual_rad)
      .def_readonly("clearance_m", &IkSolution::clearance_m)
      .def_readonly("iterations", &IkSolution::iterations)
      .def_readonly("restarts", &IkSolution::restarts)
      .def("__repr__", [](const IkSolution& s) {
        return "IkResult(status=" + std::string(py::repr(s.status)) + ", residual_m=" + std::string(py::repr(s.residual_m)) +
               ", iterations=" + std::string(py::repr(s.iterations)) + ")";
      });
  py::class_<rt::RestartOptions> restarts(ik, "RestartOptions", "Random restarts (TRAC-IK style) after the attempt from the seed.");
  def_options(restarts);
  restarts.def_readwrite("max_restarts", &rt::RestartOptions::max_restarts)
      .def_readwrite("time_budget_us", &rt::RestartOptions::time_budget_us)
      .def_readwrite("budget_in_cpu_time", &rt::RestartOptions::budget_in_cpu_time)
      .def_readwrite("generator_seed", &rt::RestartOptions::generator_seed);
  py::class_<rt::TableClearanceOptions> table_options(ik, "TableClearanceOptions", "Settings of TableClearanceIk.");
  def_options(table_options);
  table_options.def_readwrite("margin_m", &rt::TableClearanceOptions::margin_m)
      .def_readwrite("exempt_fingertips", &rt::TableClearanceOptions::exempt_fingertips)
      .def_readwrite("palm_link", &rt::TableClearanceOptions::palm_link);
}

void bind_collision(py::module_& collision) {
  using hudor::collision::Table;
  py::class_<Table>(collision, "Table", "The table the hand must not go through, in the robot's root frame.")
      .def_static(
          "halfspace",
          [](const py::object& normal, double height_m) {
            const auto n = to_array<double>(normal, "Table.halfspace: normal", {3});
            return Table::halfspace(Eigen::Vector3d(n.data()[0], n.data()[1], n.data()[2]), height_m);
          },
          py::arg("normal"), py::arg("height_m"), "The solid {x : normal . x <= height_m} (normal out of the table).")
      .def_static(
          "box",
          [](const py::object& pose, const py::object& size_m) {
            const auto s = to_array<double>(size_m, "Table.box: size_m", {3});
            return Table::box(pose_from_numpy(pose, "Table.box: pose"), Eigen::Vector3d(s.data()[0], s.data()[1], s.data()[2]));
          },
          py::arg("pose"), py::arg("size_m"), "A box of full extents size_m centred at pose (4, 4).")
      .def_property_readonly("kind", [](const Table& t) { return t.kind == Table::Kind::halfspace ? "halfspace" : "box"; })
      .def_property_readonly("normal", [](const Table& t) { return vector_to_numpy(t.normal); })
      .def_property_readonly("height_m", [](const Table& t) { return t.height_m; })
      .def_property_readonly("pose", [](const Table& t) { return pose_to_numpy(t.pose); })
      .def_property_readonly("size_m", [](const Table& t) { return vector_to_numpy(t.size_m); });
  collision.def(
      "in_frame", [](const Table& t, const py::object& H_AB) { return hudor::collision::in_frame(t, pose_from_numpy(H_AB, "in_frame: H_AB")); },
      py::arg("table"), py::arg("H_AB"), "The same solid in frame A, H_AB mapping the table's frame B to A (x_A = H_AB x_B).");
}

void bind_retarget_types(py::module_& m) {
  py::enum_<rt::Interpolation>(m, "Interpolation")
      .value("nearest", rt::Interpolation::nearest)
      .value("linear", rt::Interpolation::linear);
  py::enum_<rt::FrameSource>(m, "FrameSource").value("video", rt::FrameSource::video).value("images", rt::FrameSource::images);

  py::class_<rt::Calibration>(m, "Calibration", "H_OW (headset -> world), H_RW (robot base -> world), optional H_CW (camera -> world).")
      .def(py::init<>())
      .def_property(
          "H_OW", [](const rt::Calibration& c) { return pose_to_numpy(c.H_OW); },
          [](rt::Calibration& c, const py::object& H) { c.H_OW = pose_from_numpy(H, "Calibration.H_OW"); })
      .def_property(
          "H_RW", [](const rt::Calibration& c) { return pose_to_numpy(c.H_RW); },
          [](rt::Calibration& c, const py::object& H) { c.H_RW = pose_from_numpy(H, "Calibration.H_RW"); })
      .def_property(
          "H_CW", [](const rt::Calibration& c) { return c.H_CW ? py::object(pose_to_numpy(*c.H_CW)) : py::object(py::none()); },
          [](rt::Calibration& c, const py::object& H) {
            if (H.is_none()) c.H_CW.reset();
            else c.H_CW = pose_from_numpy(H, "Calibration.H_CW");
          })
      .def("headset_to_robot", [](const rt::Calibration& c) { return pose_to_numpy(rt::headset_to_robot<double>(c.H_RW, c.H_OW)); },
           "H_OR = H_RW^-1 H_OW: headset coordinates to robot-base coordinates (a_r = H_OR a_o).");
  m.def("load_calibration", &rt::load_calibration, py::arg("path"), "Reads a calibration file (hudor-calibration, version 1).");
  m.def("save_calibration", &rt::save_calibration, py::arg("path"), py::arg("calibration"));

  py::class_<rt::FingertipStream>(m, "FingertipStream", "Fingertip samples: time_s (K,), positions_m (K, 4, 3) index, middle, ring, thumb.")
      .def(py::init<>())
      .def_property(
          "time_s", [](const rt::FingertipStream& s) { return times_to(s.time_s); },
          [](rt::FingertipStream& s, const py::object& t) { s.time_s = times_from(t, "FingertipStream.time_s"); })
      .def_property(
          "positions_m", [](const rt::FingertipStream& s) { return fingertips_to(s.position_m); },
          [](rt::FingertipStream& s, const py::object& p) { s.position_m = fingertips_from(p, "FingertipStream.positions_m"); })
      .def_property(
          "wrist_pose", [](const rt::FingertipStream& s) { return s.has_wrist() ? py::object(poses_to(s.wrist_pose)) : py::object(py::none()); },
          [](rt::FingertipStream& s, const py::object& p) {
            if (p.is_none()) s.wrist_pose.clear();
            else s.wrist_pose = poses_from(p, "FingertipStream.wrist_pose");
          })
      .def("__len__", &rt::FingertipStream::size);
  py::class_<rt::PoseStream>(m, "PoseStream", "Rigid poses over time: time_s (K,), pose (K, 4, 4).")
      .def(py::init<>())
      .def_property(
          "time_s", [](const rt::PoseStream& s) { return times_to(s.time_s); },
          [](rt::PoseStream& s, const py::object& t) { s.time_s = times_from(t, "PoseStream.time_s"); })
      .def_property(
          "pose", [](const rt::PoseStream& s) { return poses_to(s.pose); },
          [](rt::PoseStream& s, const py::object& p) { s.pose = poses_from(p, "PoseStream.pose"); })
      .def("__len__", &rt::PoseStream::size);
  py::class_<rt::PinchEvents>(m, "PinchEvents")
      .def(py::init<>())
      .def_readwrite("start_s", &rt::PinchEvents::start_s)
      .def_readwrite("end_s", &rt::PinchEvents::end_s);
  py::class_<rt::CameraFrames>(m, "CameraFrames", "Where the camera frames are (relative to the folder) and when they were taken.")
      .def(py::init<>())
      .def_readwrite("source", &rt::CameraFrames::source)
      .def_readwrite("path", &rt::CameraFrames::path)
      .def_readwrite("image_extension", &rt::CameraFrames::image_extension)
      .def_property(
          "time_s", [](const rt::CameraFrames& f) { return times_to(f.time_s); },
          [](rt::CameraFrames& f, const py::object& t) { f.time_s = times_from(t, "CameraFrames.time_s"); })
      .def("__len__", &rt::CameraFrames::size);
  py::class_<CameraIntrinsics>(m, "CameraIntrinsics", "Pinhole intrinsics (px) with OpenCV's distortion coefficients.")
      .def(py::init<>())
      .def_readwrite("width_px", &CameraIntrinsics::width_px)
      .def_readwrite("height_px", &CameraIntrinsics::height_px)
      .def_readwrite("fx_px", &CameraIntrinsics::fx_px)
      .def_readwrite("fy_px", &CameraIntrinsics::fy_px)
      .def_readwrite("cx_px", &CameraIntrinsics::cx_px)
      .def_readwrite("cy_px", &CameraIntrinsics::cy_px)
      .def_readwrite("distortion", &CameraIntrinsics::distortion)
      .def("camera_matrix", [](const CameraIntrinsics& K) { return matrix_to_numpy(K.camera_matrix()); });
  py::class_<rt::Demonstration>(m, "Demonstration", "A demonstration folder's content except the pixels (docs/demonstration_format.md).")
      .def(py::init<>())
      .def_readwrite("task", &rt::Demonstration::task)
      .def_readwrite("fingertips", &rt::Demonstration::fingertips)
      .def_readwrite("table_marker_in_headset", &rt::Demonstration::table_marker_in_headset)
      .def_readwrite("pinch", &rt::Demonstration::pinch)
      .def_readwrite("frames", &rt::Demonstration::frames)
      .def_readwrite("intrinsics", &rt::Demonstration::intrinsics)
      .def_readwrite("calibration", &rt::Demonstration::calibration);
  m.def("load_demonstration", &rt::load_demonstration, py::arg("path"),
        "Reads and validates a demonstration folder; hudor.RetargetError names the file, the field and the value.");
  m.def("write_demonstration", &rt::write_demonstration, py::arg("path"), py::arg("demo"),
        "Writes every file of a demonstration but its frames (validated first).");
  m.def("fingertips_in_robot_frame", &rt::fingertips_in_robot_frame, py::arg("fingertips"), py::arg("calibration"),
        "The fingertip stream in robot-base coordinates: a_r = H_RW^-1 H_OW a_o.");
  m.def(
      "headset_to_world_from_table_marker",
      [](const rt::PoseStream& H_WO, int first, int last) { return pose_to_numpy(rt::headset_to_world_from_table_marker(H_WO, first, last)); },
      py::arg("table_marker_in_headset"), py::arg("first") = 5, py::arg("last") = 20,
      "H_OW from the headset's views of the table marker, samples [first, last) averaged.");
  m.def(
      "fit_rigid_transform",
      [](const py::object& src, const py::object& dst) {
        const auto s = to_array<double>(src, "fit_rigid_transform: src", {-1, 3});
        const auto d = to_array<double>(dst, "fit_rigid_transform: dst", {-1, 3});
        require_finite(s, "fit_rigid_transform: src");
        require_finite(d, "fit_rigid_transform: dst");
        const Eigen::Map<const Eigen::Matrix3Xd> ms(s.data(), 3, s.shape(0)), md(d.data(), 3, d.shape(0));
        const auto fit = rt::fit_rigid_transform(ms, md);
        return py::make_tuple(pose_to_numpy(fit.transform), fit.rms_m, fit.max_m);
      },
      py::arg("src"), py::arg("dst"), "Least-squares rigid transform dst ~ H src (points (N, 3)): (H (4, 4), rms_m, max_m).");

  py::class_<rt::AlignmentOptions> alignment_options(m, "AlignmentOptions", "Settings of align_demonstration (5 Hz, linear).");
  def_options(alignment_options);
  alignment_options.def_readwrite("rate_hz", &rt::AlignmentOptions::rate_hz)
      .def_readwrite("interpolation", &rt::AlignmentOptions::interpolation)
      .def_readwrite("max_fingertip_gap_s", &rt::AlignmentOptions::max_fingertip_gap_s)
      .def_readwrite("max_frame_gap_s", &rt::AlignmentOptions::max_frame_gap_s);
  py::class_<rt::AlignedDemonstration>(m, "AlignedDemonstration", "The demonstration on its steps: one camera frame per step at rate_hz.")
      .def_property_readonly("time_s", [](const rt::AlignedDemonstration& a) { return times_to(a.time_s); })
      .def_property_readonly("frame_index",
                             [](const rt::AlignedDemonstration& a) {
                               py::array_t<std::int64_t> out(static_cast<py::ssize_t>(a.frame_index.size()));
                               std::copy(a.frame_index.begin(), a.frame_index.end(), out.mutable_data());
                               return out;
                             })
      .def_property_readonly("fingertips_m", [](const rt::AlignedDemonstration& a) { return fingertips_to(a.fingertip_m); })
      .def_property_readonly("wrist_pose", [](const rt::AlignedDemonstration& a) {
        return a.wrist_pose.empty() ? py::object(py::none()) : py::object(poses_to(a.wrist_pose));
      })
      .def_readonly("start_s", &rt::AlignedDemonstration::start_s)
      .def_readonly("end_s", &rt::AlignedDemonstration::end_s)
      .def("__len__", &rt::AlignedDemonstration::size);
  m.def(
      "align_demonstration",
      [](const rt::Demonstration& demo, const py::object& options) {
        return rt::align_demonstration(demo, options_or_default<rt::AlignmentOptions>(options));
      },
      py::arg("demo"), py::arg("options") = py::none(),
      "The fingertips sampled at the camera frames chosen at rate_hz between the pinch start and end (in the stream's frame).");

  py::class_<rt::RetargetOptions> retarget_options(m, "RetargetOptions", "Velocity-limit handling of a retargeted trajectory.");
  def_options(retarget_options);
  retarget_options.def_readwrite("velocity_limit_scale", &rt::RetargetOptions::velocity_limit_scale)
      .def_readwrite("enforce_velocity_limits", &rt::RetargetOptions::enforce_velocity_limits);
  py::class_<rt::DemonstrationRetargetOptions> demo_options(m, "DemonstrationRetargetOptions", "alignment, trajectory, first_step_restarts.");
  def_options(demo_options);
  demo_options.def_readwrite("alignment", &rt::DemonstrationRetargetOptions::alignment)
      .def_readwrite("trajectory", &rt::DemonstrationRetargetOptions::trajectory)
      .def_readwrite("first_step_restarts", &rt::DemonstrationRetargetOptions::first_step_restarts);
}

}  // namespace hudor::python
