#pragma once
// A RobotModel in Python in one call: its kinematics (tip positions, Jacobians, poses; numpy in,
// numpy out, one configuration (dof,) or a batch (M, dof)), its names and limits, its IK solvers
// (damped least squares, gradient descent and, for a model with a hand, the table-clearance IK)
// and, for a model whose tips follow the human's fingers, the retargeting of a demonstration.
//
//   #include <hudor/python/robot.hpp>
//   #include <my/robots/my_arm.hpp>
//   HUDOR_PYTHON_ROBOT_MODULE(my_arm, my::robots::MyArm)   // import my_arm; my_arm.MyArm.tip_positions(q)
//
// or, inside a module of one's own, hudor::python::bind_robot<my::robots::MyArm>(module, "MyArm").
// The types every model shares (IkResult, the options of restarts, retargeting and alignment, the
// demonstration) are bound once, by the hudor module, which the macro imports first.
//
// Layouts: q (dof,) or (M, dof); tip positions (num_tips, 3), row t tip t (the memory of the C++
// 3 x num_tips matrix); the stacked Jacobian (3 num_tips, dof), rows 3t..3t+2 tip t; poses (4, 4).
// Values are metres and radians in the model's root frame.

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "hudor/core/random.hpp"
#include "hudor/kinematics/configuration.hpp"
#include "hudor/kinematics/hand.hpp"
#include "hudor/kinematics/robot_model.hpp"
#include "hudor/python/numpy.hpp"
#include "hudor/python/options.hpp"
#include "hudor/retarget/damped_least_squares_ik.hpp"
#include "hudor/retarget/gradient_descent_ik.hpp"
#include "hudor/retarget/ik_demonstration.hpp"
#include "hudor/retarget/table_clearance_ik.hpp"

namespace hudor {
// Hidden, as pybind11's own namespace is: its types hold Python objects.
namespace python __attribute__((visibility("hidden"))) {

/// The Python class of a robot model: the model is stateless, its functions are static methods
/// (callable on the class or on an instance).
template <RobotModel Robot>
struct RobotClass {};

/// What an IK solve returns: for one solve q (dof,) and scalars; for a batch of M, arrays of M
/// (status a list of M words).
struct IkSolution {
  py::object q, status, residual_m, orientation_residual_rad, clearance_m, iterations, restarts;
};

/// A model with a HandTraits specialisation (kinematics/hand.hpp): the collision checks and the
/// table-clearance IK know its palm.
template <class Robot>
concept HasHandTraits = requires { HandTraits<Robot>::human_fingers; };

/// A model whose every tip follows a human fingertip: a demonstration can be retargeted to it.
template <class Robot>
concept Retargetable = HasHandTraits<Robot> && follows_human_fingers<Robot>();

/// A retargeted trajectory: the joint trajectory, per-step residuals and velocity checks, and the
/// aligned demonstration it came from (none for a trajectory retargeted directly).
template <RobotModel Robot>
struct Retargeted {
  std::optional<retarget::AlignedDemonstration> aligned;
  std::vector<retarget::RetargetedFrame<Robot>> frames;
};

namespace internal {

template <std::size_t N>
py::tuple names_tuple(const std::array<std::string_view, N>& names) {
  py::tuple t(N);
  for (std::size_t i = 0; i < N; ++i) t[i] = py::str(std::string(names[i]));
  return t;
}

template <class T, std::size_t N>
py::array_t<double> read_only_vector(const std::array<T, N>& values) {
  py::array_t<double> a(static_cast<py::ssize_t>(N));
  for (std::size_t i = 0; i < N; ++i) a.mutable_data()[i] = static_cast<double>(values[i]);
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

/// q as rows of dof: one configuration (dof,) or a batch (M, dof), finite.
struct Rows {
  CArray<double> array;
  py::ssize_t count = 1;
  bool batched = false;
  [[nodiscard]] const double* row(py::ssize_t i, py::ssize_t width) const { return array.data() + i * width; }
};

inline Rows rows_of(const py::handle& obj, py::ssize_t width, const std::string& what, const char* unit = "dof") {
  Rows r{to_array<double>(obj, what)};
  if (r.array.ndim() == 1 && r.array.shape(0) == width) {
    r.count = 1;
  } else if (r.array.ndim() == 2 && r.array.shape(1) == width) {
    r.count = r.array.shape(0);
    r.batched = true;
  } else {
    throw py::value_error(what + ": shape " + shape_string(r.array) + ", expected (" + std::to_string(width) + ",) or (M, " +
                          std::to_string(width) + ") (" + unit + " = " + std::to_string(width) + ")");
  }
  require_finite(r.array, what);
  return r;
}

/// The shape of a result: dims, after the batch's count when the call was batched.
inline std::vector<py::ssize_t> result_shape(bool batched, py::ssize_t count, std::initializer_list<py::ssize_t> dims) {
  std::vector<py::ssize_t> s;
  if (batched) s.push_back(count);
  s.insert(s.end(), dims.begin(), dims.end());
  return s;
}

inline int checked_tip(int tip, int num_tips, const std::string& what) {
  if (tip < 0 || tip >= num_tips)
    throw py::value_error(what + ": tip " + std::to_string(tip) + " is outside [0, " + std::to_string(num_tips) + ")");
  return tip;
}

inline void write_pose(const Eigen::Isometry3d& H, double* out) {
  Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>> pose(out);
  pose = H.matrix();
}

/// Joint bounds from optional (dof,) arrays; the solver's own where both are None.
template <RobotModel Robot>
retarget::JointBounds<Robot> bounds_of(const py::handle& lower, const py::handle& upper,
                                       const retarget::JointBounds<Robot>& fallback, const std::string& what) {
  if (lower.is_none() && upper.is_none()) return fallback;
  if (lower.is_none() || upper.is_none()) throw py::value_error(what + ": give both lower and upper, or neither");
  retarget::JointBounds<Robot> b;
  const auto lo = to_array<double>(lower, what + ": lower", {Robot::dof});
  const auto hi = to_array<double>(upper, what + ": upper", {Robot::dof});
  for (int j = 0; j < Robot::dof; ++j) {
    b.lower[j] = lo.data()[j];
    b.upper[j] = hi.data()[j];
    if (std::isnan(b.lower[j]) || std::isnan(b.upper[j]) || !(b.lower[j] <= b.upper[j]))
      throw py::value_error(what + ": joint " + std::to_string(j) + " (" + std::string(Robot::joint_names[j]) + ") has lower " +
                            std::to_string(b.lower[j]) + " and upper " + std::to_string(b.upper[j]) +
                            ", expected lower <= upper");
  }
  return b;
}

template <RobotModel Robot, class Result>
IkSolution one_solution(const Result& r) {
  return {vector_to_numpy(r.q),
          py::str(std::string(retarget::to_string(r.status))),
          py::float_(r.residual_m),
          py::float_(r.orientation_residual_rad),
          py::float_(r.clearance_m),
          py::int_(r.iterations),
          py::int_(r.restarts)};
}

/// solve(targets, seed) of any of the solvers: targets (num_tips, 3) or (M, num_tips, 3), seed
/// (dof,) (shared by a batch) or (M, dof). Solvers that are const and hold no workspace run a
/// batch without the GIL.
template <RobotModel Robot, bool ReleaseGil, class Solver>
IkSolution solve_tips(const Solver& solver, const py::handle& targets, const py::handle& seed, const py::handle& lower,
                      const py::handle& upper, const std::string& what) {
  constexpr int T = Robot::num_tips;
  const auto t = to_array<double>(targets, what + ": targets");
  const bool batched = t.ndim() == 3;
  if (!(t.ndim() == 2 && t.shape(0) == T && t.shape(1) == 3) && !(batched && t.shape(1) == T && t.shape(2) == 3 && t.shape(0) >= 1))
    throw py::value_error(what + ": targets: shape " + shape_string(t) + ", expected (" + std::to_string(T) + ", 3) or (M, " +
                          std::to_string(T) + ", 3) (one row per tip: " + std::to_string(T) + " tips)");
  require_finite(t, what + ": targets");
  const py::ssize_t count = batched ? t.shape(0) : 1;
  const Rows seeds = rows_of(seed, Robot::dof, what + ": seed");
  if (seeds.batched && seeds.count != count)
    throw py::value_error(what + ": seed: " + std::to_string(seeds.count) + " seeds for " + std::to_string(count) + " targets");
  if (seeds.batched && !batched) throw py::value_error(what + ": seed: a batch of seeds for one target; give one seed (dof,)");
  const retarget::JointBounds<Robot> bounds = bounds_of<Robot>(lower, upper, solver.bounds(), what);
  using Result = retarget::IkResult<Robot>;
  std::vector<Result> results(static_cast<std::size_t>(count));
  {
    std::optional<py::gil_scoped_release> no_gil;
    if constexpr (ReleaseGil) no_gil.emplace();
    for (py::ssize_t m = 0; m < count; ++m) {
      const TipPositions<Robot> tips = Eigen::Map<const TipPositions<Robot>>(t.data() + m * 3 * T);
      const Configuration<Robot> q0 = Eigen::Map<const Configuration<Robot>>(seeds.row(seeds.batched ? m : 0, Robot::dof));
      results[static_cast<std::size_t>(m)] = solver.solve(tips, q0, bounds);
    }
  }
  if (!batched) return one_solution<Robot>(results[0]);
  py::array_t<double> q({count, static_cast<py::ssize_t>(Robot::dof)});
  py::array_t<double> residual(count), orientation(count), clearance(count);
  py::array_t<std::int64_t> iterations(count), restarts(count);
  py::list status;
  for (py::ssize_t m = 0; m < count; ++m) {
    const Result& r = results[static_cast<std::size_t>(m)];
    Eigen::Map<Configuration<Robot>>(q.mutable_data() + m * Robot::dof) = r.q;
    residual.mutable_data()[m] = r.residual_m;
    orientation.mutable_data()[m] = r.orientation_residual_rad;
    clearance.mutable_data()[m] = r.clearance_m;
    iterations.mutable_data()[m] = r.iterations;
    restarts.mutable_data()[m] = r.restarts;
    status.append(py::str(std::string(retarget::to_string(r.status))));
  }
  return {q, status, residual, orientation, clearance, iterations, restarts};
}

template <RobotModel Robot, class Solver>
IkSolution solve_pose(const Solver& solver, int tip, const py::handle& pose, const py::handle& seed, const std::string& what) {
  checked_tip(tip, Robot::num_tips, what);
  const Eigen::Isometry3d target = pose_from_numpy(pose, what + ": pose");
  const auto s = to_array<double>(seed, what + ": seed", {Robot::dof});
  require_finite(s, what + ": seed");
  return one_solution<Robot>(solver.solve_pose(tip, target, Eigen::Map<const Configuration<Robot>>(s.data())));
}

/// A solver class built from its options (or keyword arguments setting their fields), with
/// options, solve(targets, seed[, lower, upper]) and solve_pose(tip, pose, seed).
template <RobotModel Robot, class Solver, class Options>
py::class_<Solver> bind_solver(py::class_<RobotClass<Robot>>& cls, const std::string& robot, const char* name, const char* doc) {
  const std::string what = robot + "." + name;
  py::class_<Solver> solver(cls, name, doc);
  solver
      .def(py::init([](const py::object& options, const py::kwargs& kwargs) { return Solver(options_from<Options>(options, kwargs)); }),
           py::arg("options") = py::none(), "options, or keyword arguments setting its fields.")
      .def_property_readonly("options", &Solver::options)
      .def(
          "solve",
          [what](const Solver& s, const py::object& targets, const py::object& seed, const py::object& lower, const py::object& upper) {
            return solve_tips<Robot, true>(s, targets, seed, lower, upper, what + ".solve");
          },
          py::arg("targets"), py::arg("seed"), py::arg("lower") = py::none(), py::arg("upper") = py::none(),
          "Tip targets (num_tips, 3) or (M, num_tips, 3) from seed (dof,) or (M, dof); within [lower, upper] when given.")
      .def(
          "solve_pose",
          [what](const Solver& s, int tip, const py::object& pose, const py::object& seed) {
            return solve_pose<Robot>(s, tip, pose, seed, what + ".solve_pose");
          },
          py::arg("tip"), py::arg("pose"), py::arg("seed"), "A full pose target (4, 4) for tip `tip`.");
  return solver;
}

template <RobotModel Robot>
void bind_kinematics(py::class_<RobotClass<Robot>>& cls, const std::string& name) {
  using Tips = TipPositions<Robot>;
  constexpr int D = Robot::dof, T = Robot::num_tips, L = Robot::num_links;
  cls.attr("name") = py::str(std::string(Robot::robot_name));
  cls.attr("dof") = D;
  cls.attr("num_tips") = T;
  cls.attr("num_links") = L;
  cls.attr("joint_names") = names_tuple(Robot::joint_names);
  cls.attr("tip_names") = names_tuple(Robot::tip_names);
  cls.attr("link_names") = names_tuple(Robot::link_names);
  py::tuple types(D);
  for (int j = 0; j < D; ++j)
    types[j] = py::str(Robot::joint_types[j] == JointType::revolute     ? "revolute"
                       : Robot::joint_types[j] == JointType::continuous ? "continuous"
                                                                        : "prismatic");
  cls.attr("joint_types") = types;
  cls.attr("lower_limits") = read_only_vector(Robot::lower_limits);
  cls.attr("upper_limits") = read_only_vector(Robot::upper_limits);
  cls.attr("velocity_limits") = read_only_vector(Robot::velocity_limits);
  cls.attr("effort_limits") = read_only_vector(Robot::effort_limits);
  py::array_t<bool> hand(D);
  const std::array<bool, D> mask = retarget::hand_joint_mask<Robot>();
  for (int j = 0; j < D; ++j) hand.mutable_data()[j] = mask[static_cast<std::size_t>(j)];
  hand.attr("setflags")(py::arg("write") = false);
  cls.attr("hand_joints") = hand;

  cls.def_static(
      "tip_positions",
      [name](const py::object& q, const py::object& out) {
        const std::string what = name + ".tip_positions";
        const Rows r = rows_of(q, D, what + ": q");
        py::array_t<double> result = output_array<double>(out, result_shape(r.batched, r.count, {T, 3}), what);
        double* o = result.mutable_data();
        {
          py::gil_scoped_release no_gil;
          for (py::ssize_t m = 0; m < r.count; ++m) {
            Eigen::Map<Tips> p(o + m * 3 * T);
            Robot::tip_positions(Eigen::Map<const Configuration<Robot>>(r.row(m, D)), p);
          }
        }
        return result;
      },
      py::arg("q"), py::arg("out") = py::none(),
      "Tip positions (num_tips, 3), or (M, num_tips, 3) for q of shape (M, dof); m, root frame. out: an array to write into.");
  cls.def_static(
      "tip_jacobian",
      [name](const py::object& q, const py::object& out) {
        const std::string what = name + ".tip_jacobian";
        const Rows r = rows_of(q, D, what + ": q");
        py::array_t<double> result = output_array<double>(out, result_shape(r.batched, r.count, {3 * T, D}), what);
        double* o = result.mutable_data();
        {
          py::gil_scoped_release no_gil;
          for (py::ssize_t m = 0; m < r.count; ++m) {
            Eigen::Map<Eigen::Matrix<double, 3 * T, D, Eigen::RowMajor>> j(o + m * 3 * T * D);
            Robot::tip_jacobian(Eigen::Map<const Configuration<Robot>>(r.row(m, D)), j);
          }
        }
        return result;
      },
      py::arg("q"), py::arg("out") = py::none(),
      "Stacked position Jacobian (3 num_tips, dof), rows 3t..3t+2 tip t; (M, 3 num_tips, dof) for a batch.");
  cls.def_static(
      "tip_positions_and_jacobian",
      [name](const py::object& q) {
        const std::string what = name + ".tip_positions_and_jacobian";
        const Rows r = rows_of(q, D, what + ": q");
        py::array_t<double> positions(result_shape(r.batched, r.count, {T, 3}));
        py::array_t<double> jacobian(result_shape(r.batched, r.count, {3 * T, D}));
        double* p = positions.mutable_data();
        double* jac = jacobian.mutable_data();
        {
          py::gil_scoped_release no_gil;
          for (py::ssize_t m = 0; m < r.count; ++m) {
            Eigen::Map<Tips> pm(p + m * 3 * T);
            Eigen::Map<Eigen::Matrix<double, 3 * T, D, Eigen::RowMajor>> jm(jac + m * 3 * T * D);
            Robot::tip_positions_and_jacobian(Eigen::Map<const Configuration<Robot>>(r.row(m, D)), pm, jm);
          }
        }
        return py::make_tuple(positions, jacobian);
      },
      py::arg("q"), "(tip_positions, tip_jacobian) from one pass of the kinematics.");
  cls.def_static(
      "tip_pose",
      [name](const py::object& q, int tip) {
        const std::string what = name + ".tip_pose";
        checked_tip(tip, T, what);
        const Rows r = rows_of(q, D, what + ": q");
        py::array_t<double> result(result_shape(r.batched, r.count, {4, 4}));
        for (py::ssize_t m = 0; m < r.count; ++m)
          write_pose(Robot::tip_pose(Eigen::Map<const Configuration<Robot>>(r.row(m, D)), tip), result.mutable_data() + 16 * m);
        return result;
      },
      py::arg("q"), py::arg("tip"), "The pose (4, 4) of tip `tip` in the root frame ((M, 4, 4) for a batch).");
  cls.def_static(
      "tip_frame_jacobian",
      [name](const py::object& q, int tip) {
        const std::string what = name + ".tip_frame_jacobian";
        checked_tip(tip, T, what);
        const Rows r = rows_of(q, D, what + ": q");
        py::array_t<double> result(result_shape(r.batched, r.count, {6, D}));
        for (py::ssize_t m = 0; m < r.count; ++m) {
          Eigen::Map<Eigen::Matrix<double, 6, D, Eigen::RowMajor>> j(result.mutable_data() + 6 * D * m);
          Robot::tip_frame_jacobian(Eigen::Map<const Configuration<Robot>>(r.row(m, D)), tip, j);
        }
        return result;
      },
      py::arg("q"), py::arg("tip"),
      "Frame Jacobian (6, dof) of tip `tip`: rows 0-2 linear, 3-5 angular velocity, root frame.");
  cls.def_static(
      "link_poses",
      [name](const py::object& q) {
        const Rows r = rows_of(q, D, name + ".link_poses: q");
        py::array_t<double> result(result_shape(r.batched, r.count, {L, 4, 4}));
        std::array<Eigen::Isometry3d, L> poses;
        for (py::ssize_t m = 0; m < r.count; ++m) {
          Robot::link_poses(Eigen::Map<const Configuration<Robot>>(r.row(m, D)), poses);
          for (int l = 0; l < L; ++l) write_pose(poses[static_cast<std::size_t>(l)], result.mutable_data() + 16 * (m * L + l));
        }
        return result;
      },
      py::arg("q"), "Every link's pose (num_links, 4, 4), in link_names order.");
  cls.def_static(
      "within_limits",
      [name](const py::object& q, double tolerance) {
        const auto a = to_array<double>(q, name + ".within_limits: q", {D});
        return within_limits<Robot>(Eigen::Map<const Configuration<Robot>>(a.data()), tolerance);
      },
      py::arg("q"), py::arg("tolerance") = 0.0, "Whether every limited joint is within its limits (+- tolerance) and q has no NaN.");
  cls.def_static(
      "random_configuration", [](std::uint64_t seed) { SplitMix64 rng(seed); return vector_to_numpy(random_configuration<Robot>(rng)); },
      py::arg("seed"), "A configuration drawn uniformly within the limits (continuous joints in [-pi, pi)); the same seed, the same q.");
  cls.def_static("mid_limits", [] { return vector_to_numpy(mid_limits<Robot>()); },
                 "The middle of the limits (0 for continuous joints): the IK's posture target.");
}

template <RobotModel Robot>
void bind_ik(py::class_<RobotClass<Robot>>& cls, const std::string& name) {
  using Dls = retarget::DampedLeastSquaresIk<Robot>;
  using DlsOptions = retarget::DampedLeastSquaresOptions<Robot>;
  using Gd = retarget::GradientDescentIk<Robot>;
  using GdOptions = retarget::GradientDescentOptions<Robot>;
  constexpr int D = Robot::dof, T = Robot::num_tips;

  py::class_<DlsOptions> dls_options(cls, "DampedLeastSquaresOptions", "Settings of DampedLeastSquaresIk (the C++ defaults).");
  def_options(dls_options);
  dls_options.def_readwrite("max_iterations", &DlsOptions::max_iterations)
      .def_readwrite("position_tolerance_m", &DlsOptions::position_tolerance_m)
      .def_readwrite("orientation_tolerance_rad", &DlsOptions::orientation_tolerance_rad)
      .def_readwrite("hand_to_arm_step_ratio", &DlsOptions::hand_to_arm_step_ratio)
      .def_readwrite("damping_scale", &DlsOptions::damping_scale)
      .def_readwrite("damping_floor", &DlsOptions::damping_floor)
      .def_readwrite("posture_gain", &DlsOptions::posture_gain)
      .def_readwrite("posture_residual_m", &DlsOptions::posture_residual_m)
      .def_readwrite("orientation_weight_m_per_rad", &DlsOptions::orientation_weight_m_per_rad)
      .def_readwrite("gradient_tolerance", &DlsOptions::gradient_tolerance)
      .def_readwrite("stationary_tolerance", &DlsOptions::stationary_tolerance)
      .def_readwrite("flat_cost_fraction", &DlsOptions::flat_cost_fraction)
      .def_readwrite("stall_iterations", &DlsOptions::stall_iterations)
      .def_readwrite("restarts", &DlsOptions::restarts)
      .def_property(
          "rest", [](const DlsOptions& o) { return vector_to_numpy(o.rest); },
          [name](DlsOptions& o, const py::object& v) {
            const auto a = to_array<double>(v, name + ".DampedLeastSquaresOptions.rest", {D});
            require_finite(a, name + ".DampedLeastSquaresOptions.rest");
            o.rest = Eigen::Map<const Configuration<Robot>>(a.data());
          })
      .def_property(
          "tip_weights",
          [](const DlsOptions& o) {
            py::array_t<double> a(T);
            for (int t = 0; t < T; ++t) a.mutable_data()[t] = o.tip_weights[static_cast<std::size_t>(t)];
            return a;
          },
          [name](DlsOptions& o, const py::object& v) {
            const auto a = to_array<double>(v, name + ".DampedLeastSquaresOptions.tip_weights", {T});
            for (int t = 0; t < T; ++t) {
              if (!(a.data()[t] >= 0) || !std::isfinite(a.data()[t]))
                throw py::value_error(name + ".DampedLeastSquaresOptions.tip_weights: entry " + std::to_string(t) + " is " +
                                      std::to_string(a.data()[t]) + ", expected a finite weight >= 0");
              o.tip_weights[static_cast<std::size_t>(t)] = a.data()[t];
            }
          });

  bind_solver<Robot, Dls, DlsOptions>(cls, name, "DampedLeastSquaresIk", "Weighted damped least squares IK (retarget/damped_least_squares_ik.hpp).")
      .def_property_readonly("step_weights", [](const Dls& s) { return vector_to_numpy(s.step_weights()); });

  py::class_<GdOptions> gd_options(cls, "GradientDescentOptions", "Settings of GradientDescentIk (the reference code's).");
  def_options(gd_options);
  gd_options.def_readwrite("arm_learning_rate", &GdOptions::arm_learning_rate)
      .def_readwrite("hand_to_arm_ratio", &GdOptions::hand_to_arm_ratio)
      .def_readwrite("max_iterations", &GdOptions::max_iterations)
      .def_readwrite("tolerance_m", &GdOptions::tolerance_m)
      .def_readwrite("orientation_tolerance_rad", &GdOptions::orientation_tolerance_rad)
      .def_readwrite("pinv_damping", &GdOptions::pinv_damping)
      .def_readwrite("restarts", &GdOptions::restarts);

  bind_solver<Robot, Gd, GdOptions>(cls, name, "GradientDescentIk", "The paper's per-fingertip pseudo-inverse IK (retarget/gradient_descent_ik.hpp).")
      .def_property_readonly("learning_rates", [](const Gd& s) { return vector_to_numpy(s.learning_rates()); });

  if constexpr (HasHandTraits<Robot> && collision::CollisionRobot<Robot>) {
    using Tc = retarget::TableClearanceIk<Robot>;
    py::class_<Tc, std::unique_ptr<Tc>> tc(cls, "TableClearanceIk",
                                          "Fingertip IK that keeps the hand's other links margin_m above the table (FCL).");
    tc.def(py::init([](const collision::Table& table, const py::object& options, const py::object& ik_options) {
             return std::make_unique<Tc>(table, options_or_default<retarget::TableClearanceOptions>(options),
                                         options_or_default<DlsOptions>(ik_options));
           }),
           py::arg("table"), py::arg("options") = py::none(), py::arg("ik_options") = py::none())
        .def(
            "solve",
            [name](const Tc& s, const py::object& targets, const py::object& seed, const py::object& lower, const py::object& upper) {
              return solve_tips<Robot, false>(s, targets, seed, lower, upper, name + ".TableClearanceIk.solve");
            },
            py::arg("targets"), py::arg("seed"), py::arg("lower") = py::none(), py::arg("upper") = py::none(),
            "As DampedLeastSquaresIk.solve; clearance_m is the smallest link-table distance.")
        .def(
            "clearance_m",
            [name](const Tc& s, const py::object& q) {
              const auto a = to_array<double>(q, name + ".TableClearanceIk.clearance_m: q", {D});
              require_finite(a, name + ".TableClearanceIk.clearance_m: q");
              return s.clearance_m(Eigen::Map<const Configuration<Robot>>(a.data()));
            },
            py::arg("q"), "The smallest signed distance (m) of a checked link to the table at q.");
  }

  cls.def_static(
      "cold_start",
      [name](const py::object& targets, const py::object& seed, int max_restarts) {
        const std::string what = name + ".cold_start";
        const auto t = to_array<double>(targets, what + ": targets", {T, 3});
        const auto s = to_array<double>(seed, what + ": seed", {D});
        require_finite(t, what + ": targets");
        require_finite(s, what + ": seed");
        if (max_restarts < 0) throw py::value_error(what + ": max_restarts " + std::to_string(max_restarts) + " is negative");
        return vector_to_numpy(retarget::cold_start<Robot>(Eigen::Map<const TipPositions<Robot>>(t.data()),
                                                           Eigen::Map<const Configuration<Robot>>(s.data()), max_restarts));
      },
      py::arg("targets"), py::arg("seed"), py::arg("max_restarts") = 50,
      "A trajectory's cold first step: the default DLS from seed with reproducible random restarts.");
}

/// Calls f with the solver behind `solver` (one of the model's IK classes; None: the default DLS).
template <RobotModel Robot, class F>
auto with_solver(const py::handle& solver, const std::string& what, F&& f) {
  using Dls = retarget::DampedLeastSquaresIk<Robot>;
  using Gd = retarget::GradientDescentIk<Robot>;
  if (solver.is_none()) return f(Dls());
  if (py::isinstance<Dls>(solver)) return f(solver.cast<const Dls&>());
  if (py::isinstance<Gd>(solver)) return f(solver.cast<const Gd&>());
  if constexpr (HasHandTraits<Robot> && collision::CollisionRobot<Robot>) {
    using Tc = retarget::TableClearanceIk<Robot>;
    if (py::isinstance<Tc>(solver)) return f(solver.cast<const Tc&>());
  }
  throw py::type_error(what + ": solver must be one of this model's IK solvers (DampedLeastSquaresIk, GradientDescentIk, "
                              "TableClearanceIk) or None, got a " +
                       std::string(py::str(py::type::handle_of(solver).attr("__name__"))));
}

template <RobotModel Robot>
void bind_retargeting(py::class_<RobotClass<Robot>>& cls, const std::string& name) {
  constexpr int D = Robot::dof, T = Robot::num_tips;
  using Result = Retargeted<Robot>;
  using Frame = retarget::RetargetedFrame<Robot>;
  const auto per_frame = [](const Result& r, auto value) {
    using V = decltype(value(std::declval<const Frame&>()));
    py::array_t<V> a(static_cast<py::ssize_t>(r.frames.size()));
    for (std::size_t k = 0; k < r.frames.size(); ++k) a.mutable_data()[k] = value(r.frames[k]);
    return a;
  };
  py::class_<Result> result(cls, "RetargetedDemonstration", "A joint trajectory with its per-step fingertip residuals and velocity checks.");
  result.def_property_readonly("aligned", [](const Result& r) { return r.aligned ? py::cast(*r.aligned) : py::none(); })
      .def_property_readonly("time_s", [per_frame](const Result& r) { return per_frame(r, [](const Frame& f) { return f.time_s; }); })
      .def_property_readonly("frame_index",
                             [](const Result& r) -> py::object {
                               if (!r.aligned) return py::none();
                               py::array_t<std::int64_t> a(static_cast<py::ssize_t>(r.aligned->frame_index.size()));
                               std::copy(r.aligned->frame_index.begin(), r.aligned->frame_index.end(), a.mutable_data());
                               return a;
                             })
      .def_property_readonly("q",
                             [](const Result& r) {
                               py::array_t<double> a({static_cast<py::ssize_t>(r.frames.size()), static_cast<py::ssize_t>(D)});
                               for (std::size_t k = 0; k < r.frames.size(); ++k)
                                 Eigen::Map<Configuration<Robot>>(a.mutable_data() + k * D) = r.frames[k].q;
                               return a;
                             })
      .def_property_readonly("ik_status",
                             [](const Result& r) {
                               py::list l;
                               for (const Frame& f : r.frames) l.append(py::str(std::string(retarget::to_string(f.ik_status))));
                               return l;
                             })
      .def_property_readonly("tip_residual_m",
                             [](const Result& r) {
                               py::array_t<double> a({static_cast<py::ssize_t>(r.frames.size()), static_cast<py::ssize_t>(T)});
                               for (std::size_t k = 0; k < r.frames.size(); ++k)
                                 for (int t = 0; t < T; ++t) a.mutable_data()[k * T + t] = r.frames[k].tip_residual_m[t];
                               return a;
                             })
      .def_property_readonly("residual_m", [per_frame](const Result& r) { return per_frame(r, [](const Frame& f) { return f.residual_m; }); })
      .def_property_readonly("velocity_ok", [per_frame](const Result& r) { return per_frame(r, [](const Frame& f) { return f.velocity_ok; }); })
      .def_property_readonly("velocity_ratio",
                             [per_frame](const Result& r) { return per_frame(r, [](const Frame& f) { return f.velocity_ratio; }); })
      .def_property_readonly("limiting_joint",
                             [](const Result& r) {
                               py::list l;
                               for (const Frame& f : r.frames)
                                 l.append(f.limiting_joint < 0 ? py::object(py::none())
                                                               : py::object(py::str(std::string(Robot::joint_names[f.limiting_joint]))));
                               return l;
                             })
      .def_property_readonly("velocity_enforced",
                             [per_frame](const Result& r) { return per_frame(r, [](const Frame& f) { return f.velocity_enforced; }); })
      .def("__len__", [](const Result& r) { return r.frames.size(); })
      .def(
          "write_csv",
          [name](const Result& r, const std::filesystem::path& path) {
            if (!r.aligned) throw py::value_error(name + ".RetargetedDemonstration.write_csv: a trajectory retargeted without a demonstration has no steps to write");
            retarget::RetargetedDemonstration<Robot> d{*r.aligned, r.frames};
            retarget::write_joint_trajectory_csv(path, d);
          },
          py::arg("path"), "The joint trajectory CSV of hudor-retarget (columns in retarget/ik_demonstration.hpp), written atomically.");

  cls.def_static(
      "retarget_demonstration",
      [name](const retarget::Demonstration& demo, const py::object& calibration, const py::object& solver, const py::object& options) {
        const std::string what = name + ".retarget_demonstration";
        const retarget::Calibration c = calibration.is_none() ? demo.calibration : calibration.cast<retarget::Calibration>();
        const retarget::DemonstrationRetargetOptions o =
            options_or_default<retarget::DemonstrationRetargetOptions>(options);
        return with_solver<Robot>(solver, what, [&](const auto& s) {
          retarget::RetargetedDemonstration<Robot> d = retarget::retarget_demonstration<Robot>(demo, c, s, o);
          return Result{std::move(d.aligned), std::move(d.frames)};
        });
      },
      py::arg("demo"), py::arg("calibration") = py::none(), py::arg("solver") = py::none(), py::arg("options") = py::none(),
      "A demonstration to a joint trajectory: calibration (default: the demonstration's), 5 Hz alignment, the cold first "
      "step, then `solver` (default: DampedLeastSquaresIk) warm-started step to step.");
  cls.def_static(
      "retarget_trajectory",
      [name](const py::object& solver, const py::object& time_s, const py::object& targets, const py::object& initial,
             const py::object& options) {
        const std::string what = name + ".retarget_trajectory";
        const auto t = to_array<double>(time_s, what + ": time_s", {-1}, "S");
        const auto p = to_array<double>(targets, what + ": targets", {t.shape(0), T, 3});
        const auto q0 = to_array<double>(initial, what + ": initial", {D});
        require_finite(q0, what + ": initial");
        retarget::FingertipTrajectory<Robot> trajectory;
        trajectory.time_s.assign(t.data(), t.data() + t.shape(0));
        for (py::ssize_t k = 0; k < t.shape(0); ++k)
          trajectory.targets.push_back(Eigen::Map<const TipPositions<Robot>>(p.data() + k * 3 * T));
        const retarget::RetargetOptions o = options_or_default<retarget::RetargetOptions>(options);
        return with_solver<Robot>(solver, what, [&](const auto& s) {
          return Result{std::nullopt, retarget::retarget_trajectory(s, trajectory, Eigen::Map<const Configuration<Robot>>(q0.data()), o)};
        });
      },
      py::arg("solver"), py::arg("time_s"), py::arg("targets"), py::arg("initial"), py::arg("options") = py::none(),
      "Tip targets (S, num_tips, 3) at times time_s (S,) to joints, warm-started from `initial`; velocity limits checked.");
  cls.def_static(
      "robot_tips_from_human",
      [name](const py::object& fingertips) {
        const auto f = to_array<double>(fingertips, name + ".robot_tips_from_human: fingertips", {k_human_fingertips, 3});
        const TipPositions<Robot> tips = retarget::robot_tips_from_human<Robot>(Eigen::Map<const Eigen::Matrix<double, 3 * k_human_fingertips, 1>>(f.data()));
        py::array_t<double> out({T, 3});
        Eigen::Map<TipPositions<Robot>>(out.mutable_data()) = tips;
        return out;
      },
      py::arg("fingertips"), "The robot's tip targets (num_tips, 3) from the human's four fingertips (4, 3) (HandTraits::human_fingers).");
}

}  // namespace internal

/// Binds Robot as the class `name` of module m: kinematics, limits, IK solvers and, where the model
/// allows, retargeting (see the file comment). The shared types must be registered (import hudor).
/// A model some module has bound already (one of hudor's own, say) is not bound twice: m gets
/// that class under `name`.
template <RobotModel Robot>
py::class_<RobotClass<Robot>> bind_robot(py::module_& m, const char* name) {
  if (const py::handle bound = py::detail::get_type_handle(typeid(RobotClass<Robot>), false)) {
    m.attr(name) = bound;
    return py::reinterpret_borrow<py::class_<RobotClass<Robot>>>(bound);
  }
  py::class_<RobotClass<Robot>> cls(m, name, ("The robot model " + std::string(name) + ": static kinematics, limits, IK solvers.").c_str());
  cls.def(py::init<>());
  internal::bind_kinematics<Robot>(cls, name);
  internal::bind_ik<Robot>(cls, name);
  if constexpr (Retargetable<Robot>) internal::bind_retargeting<Robot>(cls, name);
  return cls;
}

}  // namespace python
}  // namespace hudor

/// A Python module `module_name` holding one robot model bound by hudor::python::bind_robot, under
/// the model's own class name (the last part of its C++ name).
#define HUDOR_PYTHON_ROBOT_MODULE(module_name, Robot)                                           \
  PYBIND11_MODULE(module_name, m) {                                                             \
    ::pybind11::module_::import("hudor");                                                       \
    constexpr std::string_view full_name = #Robot;                                              \
    const std::string class_name(full_name.substr(full_name.rfind(':') == std::string_view::npos \
                                                       ? 0                                      \
                                                       : full_name.rfind(':') + 1));            \
    ::hudor::python::bind_robot<Robot>(m, class_name.c_str());                                  \
  }
