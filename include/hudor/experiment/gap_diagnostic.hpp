#pragma once
// The gap diagnostic (hudor-gap): can a residual within the task's exploration mask and residual
// limit solve the task at all? It replays the retargeted demonstration with constant corrections
// of the fingertip targets on a grid inside the mask and the limit and reports, for each, the
// task's success measure and the HuDOR reward against the human video. The grid spans the world
// axes (x, y, z of the robot base frame) that the mask explores on any finger: correction c moves
// fingertip f along axis a by c_a when the mask explores (f, a), by 0 otherwise, from control step
// 1 on (as a residual policy with one constant output would; step 0 is the approach's end).

#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "hudor/core/files.hpp"
#include "hudor/experiment/error.hpp"
#include "hudor/experiment/task_session.hpp"
#include "hudor/pipeline/rewarders.hpp"

namespace hudor::experiment {

struct GapOptions {
  int levels = 5;   ///< grid values per explored axis, from -limit to +limit (odd: 0 included)
  /// 0: the demonstration's own object start, no offset; n > 0: dev starts 0 .. n-1 (start_sets.hpp;
  /// never a test start), each with the detected object offset.
  int starts = 0;
};

/// One correction of the grid and what it did over the starts.
struct GapCorrection {
  Eigen::Vector3d correction_m = Eigen::Vector3d::Zero();  ///< robot base frame
  int evaluations = 0;
  int successes = 0;
  double measure_mean = 0.0;   ///< the task's success measure (its unit)
  double measure_min = std::numeric_limits<double>::infinity();
  double reward_mean = 0.0;    ///< the raw (unscaled) HuDOR episode total against the human video
};

struct GapReport {
  std::string task;
  double residual_limit_m = 0.0;
  std::vector<int> axes;                 ///< the explored world axes (0 x, 1 y, 2 z)
  std::vector<GapCorrection> corrections;
  std::vector<Start> starts;  ///< the starts played (empty: the demonstration's own)
  /// The replays played: grid corrections x starts (the demonstration's own start counts one).
  [[nodiscard]] int episodes() const {
    int n = 0;
    for (const GapCorrection& c : corrections) n += c.evaluations;
    return n;
  }
  [[nodiscard]] int succeeding() const {
    int n = 0;
    for (const GapCorrection& c : corrections) n += c.successes == c.evaluations && c.evaluations > 0;
    return n;
  }
  /// The correction with the highest mean measure.
  [[nodiscard]] const GapCorrection& best() const {
    const GapCorrection* out = &corrections.front();
    for (const GapCorrection& c : corrections)
      if (c.measure_mean > out->measure_mean) out = &c;
    return *out;
  }
  /// The correction with the most successes (ties: the higher mean measure): the upper bound of
  /// any constant correction on these starts, chosen by the success measure.
  [[nodiscard]] const GapCorrection& best_success() const {
    const GapCorrection* out = &corrections.front();
    for (const GapCorrection& c : corrections)
      if (c.successes > out->successes || (c.successes == out->successes && c.measure_mean > out->measure_mean)) out = &c;
    return *out;
  }
  /// The correction with the highest HuDOR reward: what a learner maximising it would pick.
  [[nodiscard]] const GapCorrection& best_reward() const {
    const GapCorrection* out = &corrections.front();
    for (const GapCorrection& c : corrections)
      if (c.reward_mean > out->reward_mean) out = &c;
    return *out;
  }
  /// The zero correction (the open-loop replay), present when levels is odd.
  [[nodiscard]] const GapCorrection* zero() const {
    for (const GapCorrection& c : corrections)
      if (c.correction_m.isZero()) return &c;
    return nullptr;
  }
};

/// The world axes the mask explores on any finger (0 x, 1 y, 2 z).
template <int Tips>
[[nodiscard]] std::vector<int> explored_axes(const Eigen::Matrix<double, 3 * Tips, 1>& mask) {
  std::vector<int> axes;
  for (int a = 0; a < 3; ++a) {
    bool any = false;
    for (int f = 0; f < Tips; ++f) any = any || mask[3 * f + a] != 0.0;
    if (any) axes.push_back(a);
  }
  return axes;
}

/// The fingertip correction (3 x Tips) of grid point c: c_a on the mask's (finger, axis) pairs.
template <int Tips>
[[nodiscard]] Eigen::Matrix<double, 3, Tips> masked_correction(const Eigen::Vector3d& c, const Eigen::Matrix<double, 3 * Tips, 1>& mask) {
  Eigen::Matrix<double, 3, Tips> out;
  for (int f = 0; f < Tips; ++f)
    for (int a = 0; a < 3; ++a) out(a, f) = mask[3 * f + a] != 0.0 ? c[a] : 0.0;
  return out;
}

/// The grid's corrections: every combination of `levels` values in [-limit, limit] on the explored
/// axes (0 on the others), in lexicographic order. Throws ExperimentError for fewer than 2 levels.
[[nodiscard]] inline std::vector<Eigen::Vector3d> gap_grid(const std::vector<int>& axes, double limit_m, int levels) {
  if (levels < 2) throw ExperimentError("gap_grid: levels = " + std::to_string(levels) + ", expected at least 2");
  std::vector<Eigen::Vector3d> grid{Eigen::Vector3d::Zero()};
  for (const int a : axes) {
    std::vector<Eigen::Vector3d> next;
    for (const Eigen::Vector3d& g : grid)
      for (int k = 0; k < levels; ++k) {
        Eigen::Vector3d c = g;
        c[a] = limit_m * (-1.0 + 2.0 * k / (levels - 1));
        if (std::abs(c[a]) < 1e-15) c[a] = 0.0;
        next.push_back(c);
      }
    grid = std::move(next);
  }
  return grid;
}

/// Runs the diagnostic in session; progress(done, total) after each replay.
template <class Env, class Judge>
[[nodiscard]] GapReport run_gap_diagnostic(TaskSession<Env, Judge>& session, const GapOptions& options,
                                           const std::function<void(int, int, const GapCorrection&)>& progress = {}) {
  using Robot = typename Env::Robot;
  if (options.starts < 0) throw ExperimentError("GapOptions: starts = " + std::to_string(options.starts) + " is negative");
  const sim::TaskDescription& d = session.description();
  GapReport report;
  report.task = d.task;
  report.residual_limit_m = d.residual_limit_m;
  const Eigen::Matrix<double, 3 * Robot::num_tips, 1> mask = session.exploration_mask();
  report.axes = explored_axes<Robot::num_tips>(mask);
  const std::vector<Eigen::Vector3d> grid = gap_grid(report.axes, d.residual_limit_m, options.levels);
  std::vector<std::vector<env::ObjectPose>> starts;
  if (options.starts == 0) starts.push_back(session.demo_objects());
  for (int i = 0; i < options.starts; ++i) {
    report.starts.push_back(dev_start(i));
    starts.push_back(session.sample_objects(report.starts.back()));
  }
  const pipeline::EpisodeRewarder rewarder(pipeline::RewardKind::hudor, session.human_reference(), session.reward_settings());
  const int total = static_cast<int>(grid.size() * starts.size());
  int done = 0;
  for (const Eigen::Vector3d& c : grid) {
    GapCorrection out;
    out.correction_m = c;
    const auto correction = masked_correction<Robot::num_tips>(c, mask);
    for (std::size_t s = 0; s < starts.size(); ++s) {
      const std::string what = "correction (" + std::to_string(1e3 * c.x()) + ", " + std::to_string(1e3 * c.y()) + ", " +
                               std::to_string(1e3 * c.z()) + ") mm, start " + std::to_string(s);
      const Episode<Robot> episode = session.run(starts[s], nullptr, pipeline::ResidualMode::replay, options.starts > 0, what, correction);
      const pipeline::EpisodeObservations observations{&episode.rollout.frames, &episode.rollout.tracks};
      const double reward = rewarder.raw_rewards(observations, what).tail(episode.rollout.steps()).sum();
      ++out.evaluations;
      out.successes += episode.result.success;
      out.measure_mean += (episode.result.measure - out.measure_mean) / out.evaluations;
      out.measure_min = std::min(out.measure_min, episode.result.measure);
      out.reward_mean += (reward - out.reward_mean) / out.evaluations;
      ++done;
    }
    report.corrections.push_back(out);
    if (progress) progress(done, total, report.corrections.back());
  }
  return report;
}

/// A correction as hudor-gap's JSON writes it.
[[nodiscard]] inline nlohmann::json gap_correction_json(const GapCorrection& c) {
  return {{"correction_m", {c.correction_m.x(), c.correction_m.y(), c.correction_m.z()}},
          {"evaluations", c.evaluations},
          {"successes", c.successes},
          {"measure_mean", c.measure_mean},
          {"measure_min", c.measure_min},
          {"reward_mean", c.reward_mean}};
}

/// hudor-gap's JSON object: the report, the grid's size and starts, and the hash of the
/// demonstration it ran on (run_config.hpp's demonstration_hash; what the constant method checks).
[[nodiscard]] inline nlohmann::json gap_report_json(const GapReport& report, const GapOptions& options, const std::string& demo_hash) {
  nlohmann::json corrections = nlohmann::json::array();
  for (const GapCorrection& c : report.corrections) corrections.push_back(gap_correction_json(c));
  nlohmann::json axes = nlohmann::json::array();
  for (const int a : report.axes) axes.push_back(std::string(1, "xyz"[a]));
  nlohmann::json start_seeds = nlohmann::json::array();
  for (const Start& s : report.starts) start_seeds.push_back(s.seed);
  const GapCorrection* zero = report.zero();
  return {{"format", "hudor-gap"},
          {"task", report.task},
          {"demo_hash", demo_hash},
          {"residual_limit_m", report.residual_limit_m},
          {"levels", options.levels},
          {"starts", options.starts},
          {"start_set", options.starts > 0 ? "dev" : "demonstration"},
          {"start_seeds", start_seeds},
          {"episodes", report.episodes()},
          {"axes", axes},
          {"corrections", corrections},
          {"succeeding", report.succeeding()},
          {"best", gap_correction_json(report.best())},
          {"best_success", gap_correction_json(report.best_success())},
          {"best_reward", gap_correction_json(report.best_reward())},
          {"zero", zero ? gap_correction_json(*zero) : nlohmann::json()}};
}

/// The `constant` method's correction (hudor-eval): the grid correction with the highest HuDOR
/// reward on hudor-gap's dev starts (no success measure used), and the grid's episode count.
struct ConstantCorrection {
  Eigen::Vector3d correction_m = Eigen::Vector3d::Zero();  ///< robot base frame, on the mask's axes
  int episodes = 0;                                        ///< the grid's replays
};

/// Reads the constant correction from a hudor-gap JSON file (hudor-gap --out), checked against the
/// task and the demonstration's hash; throws ExperimentError naming the file and the field.
[[nodiscard]] inline ConstantCorrection read_constant_correction(const std::filesystem::path& file, const std::string& task,
                                                                 const std::string& demo_hash) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec))
    throw ExperimentError(file.string() + ": missing (the constant method reads hudor-gap --starts N --out RUNS/constant/gap.json)");
  const nlohmann::json j = nlohmann::json::parse(read_file<ExperimentError>(file), nullptr, false);
  const auto field = [&](const char* key) -> const nlohmann::json& {
    if (!j.is_object() || !j.contains(key)) throw ExperimentError(file.string() + ": missing field '" + key + "'");
    return j.at(key);
  };
  if (field("format") != "hudor-gap") throw ExperimentError(file.string() + ": field 'format' is not \"hudor-gap\"");
  if (field("task") != task) throw ExperimentError(file.string() + ": field 'task' = " + field("task").dump() + ", the demonstration's task is " + task);
  if (field("demo_hash") != demo_hash)
    throw ExperimentError(file.string() + ": field 'demo_hash' = " + field("demo_hash").dump() + ", but --demo hashes to '" + demo_hash +
                          "': the grid ran on another demonstration");
  if (field("start_set") != "dev")
    throw ExperimentError(file.string() + ": field 'start_set' = " + field("start_set").dump() + ": the constant correction is chosen on dev starts (--starts N)");
  const nlohmann::json& c = field("best_reward");
  if (!c.is_object() || !c.contains("correction_m") || !c["correction_m"].is_array() || c["correction_m"].size() != 3)
    throw ExperimentError(file.string() + ": field 'best_reward.correction_m' is not 3 numbers");
  ConstantCorrection out;
  for (int a = 0; a < 3; ++a) {
    const nlohmann::json& v = c["correction_m"][static_cast<std::size_t>(a)];
    if (!v.is_number() || !std::isfinite(v.get<double>())) throw ExperimentError(file.string() + ": field 'best_reward.correction_m' is not 3 numbers");
    out.correction_m[a] = v.get<double>();
  }
  if (!field("episodes").is_number_integer()) throw ExperimentError(file.string() + ": field 'episodes' is not an integer");
  out.episodes = field("episodes").get<int>();
  return out;
}

}  // namespace hudor::experiment
