#pragma once
// What the replay of a demonstration starts from (task_session.hpp plays it, on the episode engine
// every episode runs on): the demonstration's fingertip targets at the task's control rate, the IK
// that keeps the hand's links off the task's support surface, and a simulated demonstration's
// initial object poses.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hudor/collision/table.hpp"
#include "hudor/core/files.hpp"
#include "hudor/experiment/error.hpp"
#include "hudor/retarget/ik_demonstration.hpp"
#include "hudor/retarget/table_clearance_ik.hpp"
#include "hudor/sim/human_demo.hpp"
#include "hudor/sim/tasks.hpp"

namespace hudor::experiment {

/// The initial object poses (simulator world) kept in a simulated demonstration's simulation.json,
/// or nullopt for a recorded demonstration. Throws ExperimentError naming the file and the field
/// when it exists but is malformed.
[[nodiscard]] inline std::optional<std::vector<env::ObjectPose>> load_initial_objects(const std::filesystem::path& demo_dir) {
  const std::optional<nlohmann::json> truth = sim::simulation_truth(demo_dir);
  if (!truth) return std::nullopt;
  const nlohmann::json& j = *truth;
  const std::filesystem::path file = demo_dir / "simulation.json";
  const auto fail = [&](const std::string& what) -> void { throw ExperimentError(file.string() + ": " + what); };
  if (!j.contains("initial_objects") || !j["initial_objects"].is_array()) fail("field initial_objects is missing or not an array");
  std::vector<env::ObjectPose> objects;
  for (std::size_t i = 0; i < j["initial_objects"].size(); ++i) {
    const nlohmann::json& o = j["initial_objects"][i];
    const std::string field = "initial_objects[" + std::to_string(i) + "]";
    try {
      const std::vector<double> t = o.at("pose_world").at("translation_m").get<std::vector<double>>();
      const std::vector<double> q = o.at("pose_world").at("rotation_wxyz").get<std::vector<double>>();
      if (t.size() != 3 || q.size() != 4) fail(field + ".pose_world: translation_m needs 3 and rotation_wxyz 4 numbers");
      const Eigen::Quaterniond rotation(q[0], q[1], q[2], q[3]);
      if (!(std::abs(rotation.norm() - 1.0) < 1e-6)) fail(field + ".pose_world.rotation_wxyz is not a unit quaternion");
      env::ObjectPose pose;
      pose.name = o.at("body").get<std::string>();
      pose.H_OW = Eigen::Translation3d(t[0], t[1], t[2]) * rotation;
      objects.push_back(pose);
    } catch (const nlohmann::json::exception& e) {
      fail(field + ": " + e.what());
    }
  }
  return objects;
}

/// The IK of the replay and of every rollout step in the scenes: the fingertip targets, with the
/// hand's links (all but the fingertips' own bodies) kept margin_m above the task's support
/// surface with its objects at `objects` (sim::SimTask::support_surface: the table top, or the box the
/// card lies on), for a robot base at H_RW (retarget::TableClearanceIk).
template <RobotModel Robot>
[[nodiscard]] retarget::TableClearanceIk<Robot> replay_ik(const Eigen::Isometry3d& H_RW, const sim::SimTask& task,
                                                           const std::vector<env::ObjectPose>& objects, double margin_m = 0.005) {
  retarget::TableClearanceOptions options;
  options.margin_m = margin_m;
  return retarget::TableClearanceIk<Robot>(collision::in_frame(task.support_surface(objects), H_RW.inverse()), options);
}

/// The demonstration's targets at the control rate rate_hz (retarget::demonstration_targets): the
/// replayed fingertip targets a_r, before any IK.
template <RobotModel Robot>
[[nodiscard]] retarget::DemonstrationTargets<Robot> replay_targets(const retarget::Demonstration& demo, const retarget::Calibration& calibration,
                                                                   double rate_hz) {
  retarget::AlignmentOptions alignment;
  alignment.rate_hz = rate_hz;
  return retarget::demonstration_targets<Robot>(demo, calibration, alignment);
}

}  // namespace hudor::experiment
