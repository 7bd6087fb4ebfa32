#pragma once
// An episode a task session played, written to and read from the fields of a checkpoint payload
// (policy/checkpoint.hpp): how an actor in another process hands its episode to the learner
// (experiment/mpi_training.hpp). Everything the learner takes from an episode travels: the
// frames (their pixels when asked: 15.9 MB for 23 frames of 480 x 480) and point tracks the rewards score, the observations, residuals and fingertips, the IK's
// and safety layer's reports, the timings, the judge's result and trace, and the offset. Numbers
// travel as their bytes, so the episode read is the episode written, bit for bit (tested). A
// message that does not parse throws policy::PolicyError naming its source and the field.

#include <cstdint>
#include <cstring>
#include <string>

#include <opencv2/core.hpp>

#include "hudor/experiment/task_session.hpp"
#include "hudor/policy/checkpoint.hpp"

namespace hudor::experiment {

namespace internal {

/// Reads a count written by CheckpointWriter::value<std::int64_t> that must lie in [0, most].
[[nodiscard]] inline std::int64_t read_count(policy::CheckpointReader& r, const std::string& name, std::int64_t most) {
  const auto n = r.value<std::int64_t>(name);
  if (n < 0 || n > most) throw r.error(name, "is " + std::to_string(n) + ", outside [0, " + std::to_string(most) + "]");
  return n;
}

inline void write_pose(policy::CheckpointWriter& w, const std::string& name, const Eigen::Isometry3d& pose) { w.matrix(name, pose.matrix()); }
inline void read_pose(policy::CheckpointReader& r, const std::string& name, Eigen::Isometry3d& pose) {
  Eigen::Matrix4d m;
  r.matrix(name, m, 4, 4);
  pose.matrix() = m;
}

}  // namespace internal

/// The most frames, refusals, stages and judge states a message may announce (far above any task's).
inline constexpr std::int64_t k_episode_message_max_count = 100000;

/// Appends episode e under `name`; without pixels only the number of frames travels (the rewards
/// but Image-OT read the tracks alone), and they are read back as empty images.
template <RobotModel Robot>
void write_episode(policy::CheckpointWriter& w, const std::string& name, const Episode<Robot>& e, bool pixels = true) {
  const pipeline::RolloutRecord<Robot>& r = e.rollout;
  w.value(name + ".frames", static_cast<std::int64_t>(r.frames.size()));
  w.value(name + ".pixels", static_cast<std::uint8_t>(pixels));
  for (std::size_t k = 0; pixels && k < r.frames.size(); ++k) {
    const cv::Mat frame = r.frames[k].isContinuous() ? r.frames[k] : r.frames[k].clone();
    const std::string f = name + ".frame" + std::to_string(k);
    const std::int32_t shape[3] = {frame.rows, frame.cols, frame.type()};
    w.bytes(f + ".shape", shape, sizeof(shape));
    w.bytes(f, frame.data, frame.total() * frame.elemSize());
  }
  w.matrix(name + ".tracks.positions", r.tracks.positions);
  const Eigen::Array<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> visible = r.tracks.visible.template cast<std::uint8_t>();
  w.matrix(name + ".tracks.visible", visible);
  w.value(name + ".observations", static_cast<std::int64_t>(r.observations.size()));
  for (std::size_t k = 0; k < r.observations.size(); ++k) w.matrix(name + ".observation" + std::to_string(k), r.observations[k].vector());
  w.matrix(name + ".residual_m", r.residual_m);
  w.matrix(name + ".commanded_tips_m", r.commanded_tips_m);
  w.matrix(name + ".measured_tips_m", r.measured_tips_m);
  w.value(name + ".ik_not_converged", static_cast<std::int64_t>(r.ik_not_converged));
  w.value(name + ".worst_ik_residual_m", r.worst_ik_residual_m);
  w.value(name + ".min_clearance_m", r.min_clearance_m);
  w.value(name + ".refusals", static_cast<std::int64_t>(r.refusals.size()));
  for (std::size_t k = 0; k < r.refusals.size(); ++k) w.text(name + ".refusal" + std::to_string(k), r.refusals[k]);
  const double times[5] = {r.times.physics_s, r.times.render_s, r.times.tracking_s, r.times.ik_s, r.times.policy_s};
  w.bytes(name + ".times", times, sizeof(times));
  w.value(name + ".success", static_cast<std::uint8_t>(e.result.success));
  w.value(name + ".measure", e.result.measure);
  w.value(name + ".stages", static_cast<std::int64_t>(e.result.stages.size()));
  for (std::size_t k = 0; k < e.result.stages.size(); ++k) {
    w.text(name + ".stage" + std::to_string(k) + ".name", e.result.stages[k].name);
    w.value(name + ".stage" + std::to_string(k) + ".reached", static_cast<std::uint8_t>(e.result.stages[k].reached));
  }
  w.value(name + ".trace", static_cast<std::int64_t>(e.trace.size()));
  for (std::size_t k = 0; k < e.trace.size(); ++k) {
    const env::TaskState& s = e.trace[k];
    const std::string t = name + ".state" + std::to_string(k);
    w.value(t + ".time_s", s.time_s);
    internal::write_pose(w, t + ".object_pose", s.object_pose);
    w.value(t + ".joint_rad", s.joint_rad);
    w.value(t + ".hand_contacts", static_cast<std::int64_t>(s.hand_contacts));
    internal::write_pose(w, t + ".placed_pose", s.placed_pose);
  }
  w.matrix(name + ".offset_m", e.offset_m);
}

/// Reads what write_episode() wrote under `name` into e (replacing it).
template <RobotModel Robot>
void read_episode(policy::CheckpointReader& r, const std::string& name, Episode<Robot>& e) {
  constexpr int axes = 3 * Robot::num_tips;
  constexpr std::int64_t most = k_episode_message_max_count;
  pipeline::RolloutRecord<Robot>& out = e.rollout;
  out = {};
  const std::int64_t frames = internal::read_count(r, name + ".frames", most);
  const bool pixels = r.value<std::uint8_t>(name + ".pixels") != 0;
  if (!pixels) out.frames.resize(static_cast<std::size_t>(frames));
  for (std::int64_t k = 0; pixels && k < frames; ++k) {
    const std::string f = name + ".frame" + std::to_string(k);
    std::int32_t shape[3] = {0, 0, 0};
    r.bytes(f + ".shape", shape, sizeof(shape));
    if (shape[0] <= 0 || shape[1] <= 0 || shape[0] > 100000 || shape[1] > 100000 || (shape[2] != CV_8UC3 && shape[2] != CV_8UC1))
      throw r.error(f + ".shape", "is " + std::to_string(shape[0]) + " x " + std::to_string(shape[1]) + " of type " + std::to_string(shape[2]) +
                                      ": not an 8-bit image");
    const std::string data = r.text(f);
    cv::Mat frame(shape[0], shape[1], shape[2]);
    if (data.size() != frame.total() * frame.elemSize())
      throw r.error(f, "holds " + std::to_string(data.size()) + " bytes, a " + std::to_string(shape[0]) + " x " + std::to_string(shape[1]) +
                           " frame needs " + std::to_string(frame.total() * frame.elemSize()));
    std::memcpy(frame.data, data.data(), data.size());
    out.frames.push_back(frame);
  }
  r.matrix(name + ".tracks.positions", out.tracks.positions, 2, -1);
  Eigen::Array<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> visible;
  r.matrix(name + ".tracks.visible", visible, -1, -1);
  if (visible.size() != out.tracks.positions.cols())
    throw r.error(name + ".tracks.visible", "holds " + std::to_string(visible.size()) + " flags for " + std::to_string(out.tracks.positions.cols()) +
                                                " point positions");
  out.tracks.visible = visible != 0;
  const std::int64_t observations = internal::read_count(r, name + ".observations", most);
  for (std::int64_t k = 0; k < observations; ++k) {
    Eigen::Matrix<float, policy::residual_obs_dim<Robot::num_tips>, 1> v;
    r.matrix(name + ".observation" + std::to_string(k), v, v.rows(), 1);
    policy::ResidualObservation<float, Robot::num_tips> o;
    o.targets = v.template segment<axes>(0);
    o.fingertip_change = v.template segment<axes>(axes);
    o.object_centroid = v.template segment<2>(2 * axes);
    o.object_motion = v.template segment<3>(2 * axes + 2);
    out.observations.push_back(o);
  }
  r.matrix(name + ".residual_m", out.residual_m, axes, -1);
  r.matrix(name + ".commanded_tips_m", out.commanded_tips_m, axes, -1);
  r.matrix(name + ".measured_tips_m", out.measured_tips_m, axes, -1);
  out.ik_not_converged = static_cast<int>(internal::read_count(r, name + ".ik_not_converged", most));
  out.worst_ik_residual_m = r.value<double>(name + ".worst_ik_residual_m");
  out.min_clearance_m = r.value<double>(name + ".min_clearance_m");
  const std::int64_t refusals = internal::read_count(r, name + ".refusals", most);
  for (std::int64_t k = 0; k < refusals; ++k) out.refusals.push_back(r.text(name + ".refusal" + std::to_string(k)));
  double times[5] = {0, 0, 0, 0, 0};
  r.bytes(name + ".times", times, sizeof(times));
  out.times = {times[0], times[1], times[2], times[3], times[4]};
  e.result = {};
  e.result.success = r.value<std::uint8_t>(name + ".success") != 0;
  e.result.measure = r.value<double>(name + ".measure");
  const std::int64_t stages = internal::read_count(r, name + ".stages", most);
  for (std::int64_t k = 0; k < stages; ++k) {
    env::Stage s;
    s.name = r.text(name + ".stage" + std::to_string(k) + ".name");
    s.reached = r.value<std::uint8_t>(name + ".stage" + std::to_string(k) + ".reached") != 0;
    e.result.stages.push_back(s);
  }
  e.trace.clear();
  const std::int64_t states = internal::read_count(r, name + ".trace", most);
  for (std::int64_t k = 0; k < states; ++k) {
    env::TaskState s;
    const std::string t = name + ".state" + std::to_string(k);
    s.time_s = r.value<double>(t + ".time_s");
    internal::read_pose(r, t + ".object_pose", s.object_pose);
    s.joint_rad = r.value<double>(t + ".joint_rad");
    s.hand_contacts = static_cast<int>(internal::read_count(r, t + ".hand_contacts", most));
    internal::read_pose(r, t + ".placed_pose", s.placed_pose);
    e.trace.push_back(s);
  }
  r.matrix(name + ".offset_m", e.offset_m, 3, 1);
}

}  // namespace hudor::experiment
