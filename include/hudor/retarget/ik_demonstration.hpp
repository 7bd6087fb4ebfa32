#pragma once
// A recorded demonstration -> a robot joint trajectory: the fingertips in the headset frame are
// mapped to the robot base (a_r = H_RW^-1 H_OW a_o), aligned with the camera frames and cut to
// the pinch (alignment.hpp), then retargeted frame to frame (trajectory_retarget.hpp). The
// first step is solved cold, from the rest pose with reproducible random restarts; every later
// step is warm-started from the one before.
//
// The joint trajectory CSV (write_joint_trajectory_csv), one row per aligned step:
//   step            0-based step index
//   time_s          the step's time (its camera frame's timestamp, s)
//   frame           the camera frame index of the step
//   <joint names>   q, one column per joint in the model's q order (rad)
//   ik_status       converged | max_iterations | stalled | unreachable
//   residual_<tip>_m  |FK(q) - target| of each fingertip (m), tips in the model's order
//   residual_max_m  the largest of them (m)
//   velocity_ok     1 if every joint's step from the previous row is within its velocity limit
//                   (times velocity_limit_scale), else 0; 1 on the first row
//   velocity_ratio  the largest |dq_j| / (v_max_j dt): above 1 breaks a limit
//   limiting_joint  the joint of velocity_ratio (name; empty on the first row)
//   velocity_enforced  1 if the step was re-solved inside the velocity box (see RetargetOptions)

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "hudor/core/files.hpp"
#include "hudor/retarget/alignment.hpp"
#include "hudor/retarget/damped_least_squares_ik.hpp"
#include "hudor/retarget/demonstration.hpp"
#include "hudor/retarget/trajectory_retarget.hpp"

namespace hudor::retarget {

struct DemonstrationRetargetOptions {
  AlignmentOptions alignment;  ///< 5 Hz, linear interpolation by default
  RetargetOptions trajectory;  ///< velocity limit handling
  int first_step_restarts = 50;  ///< random restarts for the cold first step
};

/// The aligned steps and the joint trajectory on them.
template <RobotModel Robot>
struct RetargetedDemonstration {
  AlignedDemonstration aligned;  ///< fingertips in the robot base frame
  std::vector<RetargetedFrame<Robot>> frames;
};

/// Throws RetargetError unless the model's tips follow the human's fingertips consistently: each
/// tip follows the fingertip HandTraits<Robot>::human_fingers names, and a tip whose name contains
/// a finger's name (index, middle, ring, thumb) follows that finger. Which human fingertip a tip
/// follows is checked at compile time (check_hand_traits).
template <RobotModel Robot>
void check_fingertip_order() {
  check_hand_traits<Robot>();
  for (int t = 0; t < Robot::num_tips; ++t) {
    const std::string_view tip = Robot::tip_names[static_cast<std::size_t>(t)];
    const int follows = HandTraits<Robot>::human_fingers[static_cast<std::size_t>(t)];
    for (int f = 0; f < k_num_fingertips; ++f)
      if (f != follows && tip.find(k_fingertip_names[static_cast<std::size_t>(f)]) != std::string_view::npos)
        throw RetargetError("robot model: tip " + std::to_string(t) + " is '" + std::string(tip) + "' but follows the human's " +
                            std::string(k_fingertip_names[static_cast<std::size_t>(follows)]) + " fingertip (HandTraits::human_fingers)");
  }
}

/// The robot's fingertips (3 x num_tips) from the human's four (stacked by fingertip,
/// 3 * k_num_fingertips): tip t takes fingertip HandTraits<Robot>::human_fingers[t]. For a
/// demonstration's positions (the replay's targets) and a task's per-finger axes (its exploration mask).
template <RobotModel Robot, class Derived>
[[nodiscard]] TipPositions<Robot> robot_tips_from_human(const Eigen::MatrixBase<Derived>& human) {
  check_hand_traits<Robot>();
  static_assert(Derived::RowsAtCompileTime == 3 * k_num_fingertips || Derived::RowsAtCompileTime == Eigen::Dynamic);
  eigen_assert(human.rows() == 3 * k_num_fingertips && human.cols() == 1);
  TipPositions<Robot> out;
  for (int t = 0; t < Robot::num_tips; ++t)
    out.col(t) = human.template segment<3>(3 * HandTraits<Robot>::human_fingers[static_cast<std::size_t>(t)]);
  return out;
}

/// A demonstration's fingertip targets for the robot, before any IK: demo's fingertips in the robot
/// base frame (a_r = H_RW^-1 H_OW a_o with `calibration`), aligned with its camera frames and cut to
/// the pinch (alignment, e.g. at the control rate), and the robot's tips at each aligned step
/// (robot_tips_from_human; the trajectory's times are the aligned steps'). The one way a
/// demonstration becomes targets: hudor-retarget's joint trajectory, the replay and the residual
/// policy's base targets in every episode start here.
template <RobotModel Robot>
struct DemonstrationTargets {
  AlignedDemonstration aligned;
  FingertipTrajectory<Robot> trajectory;
};

template <RobotModel Robot>
[[nodiscard]] DemonstrationTargets<Robot> demonstration_targets(const Demonstration& demo, const Calibration& calibration,
                                                                const AlignmentOptions& alignment) {
  check_fingertip_order<Robot>();
  DemonstrationTargets<Robot> out;
  out.aligned = align_demonstration(fingertips_in_robot_frame(demo.fingertips, calibration), demo.frames.time_s, demo.pinch, alignment);
  out.trajectory.time_s = out.aligned.time_s;
  out.trajectory.targets.resize(out.aligned.time_s.size());
  for (std::size_t k = 0; k < out.trajectory.targets.size(); ++k)
    out.trajectory.targets[k] = robot_tips_from_human<Robot>(out.aligned.fingertip_m.col(static_cast<Eigen::Index>(k)));
  return out;
}

/// Retargets `demo` with `calibration` (e.g. a file given on the command line, or
/// demo.calibration) using `solver` for every step after the first.
template <RobotModel Robot, class Solver>
RetargetedDemonstration<Robot> retarget_demonstration(const Demonstration& demo, const Calibration& calibration,
                                                      const Solver& solver,
                                                      const DemonstrationRetargetOptions& options = {}) {
  DemonstrationTargets<Robot> targets = demonstration_targets<Robot>(demo, calibration, options.alignment);
  RetargetedDemonstration<Robot> out;
  out.aligned = std::move(targets.aligned);
  const Configuration<Robot> start =
      cold_start<Robot>(targets.trajectory.targets.front(), DampedLeastSquaresOptions<Robot>().rest, options.first_step_restarts);
  out.frames = retarget_trajectory(solver, targets.trajectory, start, options.trajectory);
  return out;
}

/// Writes the joint trajectory CSV described at the top of this file; throws RetargetError
/// naming the file when it cannot be written.
template <RobotModel Robot>
void write_joint_trajectory_csv(const std::filesystem::path& file, const RetargetedDemonstration<Robot>& result) {
  // Appended piece by piece: GCC 12 warns (-Wrestrict, a false positive) on "," + std::string.
  std::string out = "step,time_s,frame";
  const auto field = [&out](std::string_view text) {
    out += ',';
    out += text;
  };
  for (const auto& name : Robot::joint_names) field(name);
  field("ik_status");
  for (const auto& tip : Robot::tip_names) {
    field("residual_");
    out += tip;
    out += "_m";
  }
  out += ",residual_max_m,velocity_ok,velocity_ratio,limiting_joint,velocity_enforced\n";
  char buffer[64];
  const auto number = [&](double v) {
    std::snprintf(buffer, sizeof buffer, "%.17g", v);
    field(buffer);
  };
  for (std::size_t k = 0; k < result.frames.size(); ++k) {
    const RetargetedFrame<Robot>& f = result.frames[k];
    out += std::to_string(k);
    number(f.time_s);
    field(std::to_string(result.aligned.frame_index[k]));
    for (int j = 0; j < Robot::dof; ++j) number(f.q[j]);
    field(to_string(f.ik_status));
    for (int t = 0; t < Robot::num_tips; ++t) number(f.tip_residual_m[t]);
    number(f.residual_m);
    field(f.velocity_ok ? "1" : "0");
    number(f.velocity_ratio);
    field(f.limiting_joint >= 0 ? Robot::joint_names[f.limiting_joint] : std::string_view());
    field(f.velocity_enforced ? "1" : "0");
    out += '\n';
  }
  write_file_atomically<RetargetError>(file, out);  // a kill leaves the old file or the new one
}

}  // namespace hudor::retarget
