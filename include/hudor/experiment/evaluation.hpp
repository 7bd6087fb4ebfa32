#pragma once
// The paper's evaluation protocol in a task session (hudor-eval): N object starts drawn over the
// task's area (the test set's starts 0..N-1 by default, or the dev set's: start_sets.hpp), each
// played once by every method: the open-loop replay and
// the residual policies of training runs (RUNS/<method>/, the actor's mean action): best_checkpoint.bin
// (the policy at the end of its best window of training rewards, best.json) or checkpoint.bin (the
// last). Everything that
// can be refused is refused before the first episode: an output that exists (unless --force), a run
// folder that is missing or whose run.json names another reward, task or demonstration, a checkpoint
// that does not load. The outputs (eval.csv, steps.csv, the JSON rows) are written atomically at the
// end; a signal stops the evaluation between two episodes and writes nothing.

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "hudor/core/arguments.hpp"
#include "hudor/core/cleanup.hpp"
#include "hudor/core/files.hpp"
#include "hudor/core/statistics.hpp"
#include "hudor/experiment/bc_training.hpp"
#include "hudor/experiment/error.hpp"
#include "hudor/experiment/gap_diagnostic.hpp"
#include "hudor/experiment/run_config.hpp"
#include "hudor/experiment/task_session.hpp"
#include "hudor/experiment/training.hpp"
#include "hudor/pipeline/trainer.hpp"

namespace hudor::experiment {

/// What an evaluation was asked to do.
struct EvaluationRequest {
  std::vector<std::string> methods{"replay", "hudor", "point_ot", "image_ot"};
  std::optional<std::filesystem::path> runs;      ///< RUNS: the training runs, RUNS/<method>/
  StartSet starts = StartSet::test;               ///< the set the starts are drawn from (dev or test)
  int configs = 30;                               ///< object starts per method
  double area_scale = 1.0;                        ///< the task's area scaled about its centre
  bool offset = true;                             ///< the detected object's offset applied
  std::optional<std::filesystem::path> out_dir;   ///< eval.csv and steps.csv go here
  std::optional<std::filesystem::path> json_out;  ///< the JSON rows go here
  bool force = false;                             ///< replace existing outputs
  std::string checkpoint = "best";                ///< "best" (best_checkpoint.bin) or "last" (checkpoint.bin)
  std::string robot_hash;                         ///< file_hash of the session's robot: a run of another robot is refused
};

/// One method's results over the starts.
struct MethodResult {
  std::string method;
  int episodes_trained = 0;
  std::optional<std::uint64_t> training_seed;  ///< the run's seed (run.json; none for the replay and the constant)
  /// The constant method's correction, or a training run's base correction (robot base frame, m).
  std::optional<Eigen::Vector3d> correction_m;
  int grid_episodes = 0;  ///< the replays of hudor-gap's grid that chose correction_m (0: none)
  std::vector<std::uint64_t> seeds;
  std::vector<double> measures;
  std::vector<bool> successes;
  std::vector<int> ik_not_converged;
  std::vector<long> refused;
  std::vector<std::string> stage_names;  ///< the task's stages (Table III), in order
  std::vector<int> stage_counts;         ///< starts that reached each stage
  std::vector<std::string> stages_reached;  ///< per start: the stages reached, "+"-joined
  std::string steps_rows;  ///< steps.csv's rows of this method's episodes (step_csv_rows), when --out is asked for
};

/// steps.csv's header: what each episode did step by step. The object's displacement from its start
/// (world frame, m) and its articulation (rad), the judge's ground truth, and the hand's contacts
/// with it (empty fields where the judge records no state, e.g. an operator on the robot); the
/// residual of each fingertip axis (robot base frame, m; 0 at step 0, the first configuration, and
/// for the replay); the fingertips measured after the step (FK of the measured joints, robot base
/// frame, m).
template <RobotModel Robot>
[[nodiscard]] std::string step_csv_header() {
  std::string h = "task,method,config,step,object_dx_m,object_dy_m,object_dz_m,object_joint_rad,hand_contacts";
  for (const char* what : {"residual", "measured"})
    for (int i = 0; i < Robot::num_tips; ++i)
      for (const char* axis : {"x", "y", "z"}) h += std::string(",") + what + "_" + std::string(Robot::tip_names[static_cast<std::size_t>(i)]) + "_" + axis + "_m";
  return h + "\n";
}

/// steps.csv's rows of one episode: one per step k = 0 .. T-1 (the state after step k's command).
template <RobotModel Robot>
[[nodiscard]] std::string step_csv_rows(const std::string& task, const std::string& method, int config, const Episode<Robot>& episode) {
  std::ostringstream csv;
  csv << std::setprecision(6);
  const auto& r = episode.rollout;
  const Eigen::Index steps = r.measured_tips_m.cols();
  const bool truth = !episode.trace.empty();
  if (truth && episode.trace.size() != static_cast<std::size_t>(steps))
    throw ExperimentError(task + "/" + method + ": configuration " + std::to_string(config) + ": " + std::to_string(episode.trace.size()) +
                          " judged states for " + std::to_string(steps) + " steps");
  for (Eigen::Index k = 0; k < steps; ++k) {
    csv << task << ',' << method << ',' << config << ',' << k;
    if (truth) {
      const env::TaskState& s = episode.trace[static_cast<std::size_t>(k)];
      const Eigen::Vector3d d = s.object_pose.translation() - episode.trace.front().object_pose.translation();
      csv << ',' << d.x() << ',' << d.y() << ',' << d.z() << ',' << s.joint_rad << ',' << s.hand_contacts;
    } else {
      csv << ",,,,,";
    }
    for (Eigen::Index i = 0; i < r.residual_m.rows(); ++i) csv << ',' << (k == 0 ? 0.0 : r.residual_m(i, k - 1));
    for (Eigen::Index i = 0; i < r.measured_tips_m.rows(); ++i) csv << ',' << r.measured_tips_m(i, k);
    csv << '\n';
  }
  return csv.str();
}

/// The output files of a request (eval.csv, steps.csv and the JSON rows file, those asked for).
[[nodiscard]] inline std::vector<std::filesystem::path> evaluation_outputs(const EvaluationRequest& request) {
  std::vector<std::filesystem::path> files;
  if (request.out_dir) {
    files.push_back(*request.out_dir / "eval.csv");
    files.push_back(*request.out_dir / "steps.csv");
  }
  if (request.json_out) files.push_back(*request.json_out);
  return files;
}

/// The file the constant method reads: RUNS/constant/gap.json (hudor-gap --out).
[[nodiscard]] inline std::filesystem::path constant_correction_file(const std::filesystem::path& runs) { return runs / "constant" / "gap.json"; }

/// What an evaluation reads, each with the option that names it: the demonstration folder, the
/// task files, the robot and every method's run.json and checkpoints.
[[nodiscard]] inline std::vector<std::pair<std::filesystem::path, std::string>> evaluation_inputs(const EvaluationRequest& request,
                                                                                                  const TaskSessionOptions& options) {
  std::vector<std::pair<std::filesystem::path, std::string>> inputs{{options.demo_dir, "--demo"}, {options.tasks_dir, "--tasks"}, {options.robot_urdf, "--robot"}};
  if (!options.object_file.empty()) inputs.emplace_back(options.object_file, "--object");
  if (!request.runs) return inputs;
  for (const std::string& method : request.methods) {
    if (method == "constant")
      inputs.emplace_back(constant_correction_file(*request.runs), "--runs");
    else if (is_bc_method_name(method))
      for (const char* file : {BcRunFiles::config, BcRunFiles::checkpoint}) inputs.emplace_back(*request.runs / method / file, "--runs");
    else if (method != "replay")
      for (const char* file : {RunFiles::config, RunFiles::best_checkpoint, RunFiles::checkpoint}) inputs.emplace_back(*request.runs / method / file, "--runs");
  }
  return inputs;
}

/// Refuses (ExperimentError naming the file) outputs that exist without force, that cannot be
/// written (their folder must take files now: --out's is made if missing, --json-out's must exist),
/// that are one of the inputs, or that are one another.
inline void check_evaluation_outputs(const EvaluationRequest& request, const std::vector<std::pair<std::filesystem::path, std::string>>& inputs = {}) {
  std::error_code ec;
  if (request.out_dir) check_creatable_folder<ExperimentError>(*request.out_dir, "--out");
  const std::vector<std::filesystem::path> files = evaluation_outputs(request);
  for (std::size_t i = 0; i < files.size(); ++i) {
    const std::filesystem::path& file = files[i];
    const std::string flag = file == request.json_out ? "--json-out" : "--out";
    // --out is made (and locked) before the work; --json-out's folder must exist unless it is in --out.
    const bool made = flag == "--out" || (request.out_dir && !std::filesystem::relative(std::filesystem::absolute(file, ec).parent_path(),
                                                                                         std::filesystem::absolute(*request.out_dir, ec), ec)
                                                                   .string()
                                                                   .starts_with(".."));
    check_writable_file<ExperimentError>(file, flag, made);
    if (!made) check_folder_takes_files<ExperimentError>(file, flag);
    for (const auto& [input, input_flag] : inputs) check_output_not_input<ExperimentError>(file, flag, input, input_flag);
    for (std::size_t k = 0; k < i; ++k)
      if (same_file(file, files[k])) throw ExperimentError(flag + " '" + file.string() + "' is also the evaluation's " + files[k].filename().string() + ": choose another output");
    if (std::filesystem::exists(file, ec) && !request.force)
      throw ExperimentError(file.string() + " exists (an earlier evaluation): pass --force to replace it, or choose another output");
  }
}

/// Whether `method` names a method hudor-eval plays: replay, constant (the grid correction with the
/// highest HuDOR reward on dev starts, RUNS/constant/gap.json), a training run's
/// (method_name: hudor, point_ot, image_ot, each also with _held) or a BC run's (bc_1, bc_30,
/// pointcloud_bc: hudor-bc-train's, bc_training.hpp).
[[nodiscard]] inline bool is_method_name(const std::string& method) {
  if (method == "replay" || method == "constant" || is_bc_method_name(method)) return true;
  for (const pipeline::RewardKind k : {pipeline::RewardKind::hudor, pipeline::RewardKind::point_ot, pipeline::RewardKind::image_ot})
    for (const PolicyVariant v : {PolicyVariant::per_step, PolicyVariant::held})
      if (method == method_name(k, v)) return true;
  return false;
}

/// The run of a method: RUNS/<method>/run.json, checked against the method's name, the session's
/// task, demonstration (expected_demo_hash) and robot (expected_robot_hash, unless empty; a
/// version-1 run.json has no hashes to check).
[[nodiscard]] inline RunConfig read_method_run(const std::filesystem::path& runs, const std::string& method, const std::string& task,
                                               const std::string& expected_demo_hash, const std::string& expected_robot_hash = {}) {
  const std::filesystem::path file = runs / method / "run.json";
  const RunConfig config = RunConfig::read(file);
  if (method_name(config) != method)
    throw ExperimentError(file.string() + ": fields 'reward' = '" + pipeline::reward_name(config.reward) + "' and 'policy' = '" +
                          policy_variant_name(config.policy) + "': the run in folder '" + method + "' is " + method_name(config) +
                          ", not what its name says");
  if (config.task != task)
    throw ExperimentError(file.string() + ": field 'task' = '" + config.task + "', the demonstration's task is " + task);
  if (config.version >= 2 && config.demo_hash != expected_demo_hash)
    throw ExperimentError(file.string() + ": field 'demo_hash' = '" + config.demo_hash + "', but --demo hashes to '" + expected_demo_hash +
                          "': the run was trained on another demonstration");
  if (config.version >= 2 && !expected_robot_hash.empty() && config.robot_hash != expected_robot_hash)
    throw ExperimentError(file.string() + ": field 'robot_hash' = '" + config.robot_hash + "', but --robot hashes to '" + expected_robot_hash +
                          "': the run was trained with another robot model");
  return config;
}

/// The trained policy of method (method_name's: hudor, point_ot, ..., each also with _held) in
/// RUNS/<method>/: its run checked against the session (read_method_run: task, demonstration,
/// robot unless robot_hash is empty) and its checkpoint ("best": best_checkpoint.bin, "last":
/// checkpoint.bin), which must be the run's, loaded into a trainer built as the run's.
template <class Env, class Judge, class Robot = typename Env::Robot>
[[nodiscard]] std::unique_ptr<pipeline::ResidualTrainer<Robot::num_tips>> load_method(TaskSession<Env, Judge>& session,
                                                                                     const std::filesystem::path& runs, const std::string& method,
                                                                                     const std::string& checkpoint, const std::string& demo_hash,
                                                                                     const std::string& robot_hash = {}) {
  const RunConfig config = read_method_run(runs, method, session.description().task, demo_hash, robot_hash);
  auto trainer = std::make_unique<pipeline::ResidualTrainer<Robot::num_tips>>(
      policy_config<Robot::num_tips>(session.description(), session.exploration_mask(), config, session.steps() - 1),
      pipeline::EpisodeRewarder(config.reward, session.human_reference(), session.reward_settings()));
  const std::filesystem::path file = runs / method / (checkpoint == "best" ? RunFiles::best_checkpoint : RunFiles::checkpoint);
  std::error_code ec;
  if (!std::filesystem::exists(file, ec))
    throw ExperimentError(file.string() + ": missing" + (checkpoint == "best" ? " (a run from before best checkpoints were kept: pass --checkpoint last)" : ""));
  // The checkpoint must be the run's: its task, demonstration and robot (one from before
  // checkpoints recorded them is taken on its run.json's word, as a version-1 run.json is).
  trainer->set_identity({session.description().task, demo_hash, config.version >= 2 ? config.robot_hash : std::string()});
  trainer->load_checkpoint(file, true);
  return trainer;
}

/// The policies of the methods (null for the replay, the constant correction and the BC methods,
/// load_bc_methods), every run checked and its checkpoint loaded.
template <class Env, class Judge, class Robot = typename Env::Robot>
[[nodiscard]] std::vector<std::unique_ptr<pipeline::ResidualTrainer<Robot::num_tips>>> load_methods(TaskSession<Env, Judge>& session,
                                                                                   const EvaluationRequest& request,
                                                                                   const std::string& demo_hash) {
  std::vector<std::unique_ptr<pipeline::ResidualTrainer<Robot::num_tips>>> trainers;
  for (const std::string& method : request.methods) {
    if (method == "replay" || method == "constant" || is_bc_method_name(method)) {
      trainers.emplace_back();
      continue;
    }
    if (!request.runs) throw ArgumentError("--runs is required for the methods other than replay");
    trainers.push_back(load_method(session, *request.runs, method, request.checkpoint, demo_hash, request.robot_hash));
  }
  return trainers;
}

/// The BC methods' runs (null for every other method), each checked and its checkpoint loaded
/// (load_bc_method: a missing run folder is an error naming it).
template <class Env, class Judge>
[[nodiscard]] std::vector<std::unique_ptr<BcMethod>> load_bc_methods(TaskSession<Env, Judge>& session, const EvaluationRequest& request,
                                                                     const std::string& demo_hash) {
  std::vector<std::unique_ptr<BcMethod>> out;
  for (const std::string& method : request.methods) {
    if (!is_bc_method_name(method)) {
      out.emplace_back();
      continue;
    }
    if (!request.runs) throw ArgumentError("--runs is required for the methods other than replay");
    out.push_back(std::make_unique<BcMethod>(load_bc_method(session, *request.runs, method, demo_hash, request.robot_hash)));
  }
  return out;
}

/// What an evaluation's rows say about where they come from: the start set, the demonstration's
/// seed (simulation.json's; none for a recorded demonstration), the area, the offset, the checkpoint.
struct EvaluationContext {
  StartSet starts = StartSet::test;
  std::optional<std::uint64_t> demo_seed;
  double area_scale = 1.0;
  bool offset = true;
  std::string checkpoint = "best";
  std::string object;  ///< the new object's variant (TaskSessionOptions::object_file; "": the task's own)
};

/// The protocol's JSON row of a method (mean and population std of the measure); throws
/// ExperimentError for a measure that is not finite (the JSON would not be valid).
[[nodiscard]] inline nlohmann::json summary_row(const std::string& task, const std::string& unit, const MethodResult& r,
                                                const EvaluationContext& context) {
  const double n = static_cast<double>(r.measures.size());
  double mean = 0, var = 0;
  for (std::size_t i = 0; i < r.measures.size(); ++i) {
    if (!std::isfinite(r.measures[i]))
      throw ExperimentError(task + "/" + r.method + ": configuration " + std::to_string(i) + ": the measure is " + std::to_string(r.measures[i]));
    mean += r.measures[i] / n;
  }
  for (const double m : r.measures) var += (m - mean) * (m - mean) / n;
  int ik = 0;
  long refused = 0;
  for (std::size_t i = 0; i < r.measures.size(); ++i) {
    ik += r.ik_not_converged[i];
    refused += r.refused[i];
  }
  nlohmann::json stages = nlohmann::json::array();
  for (std::size_t k = 0; k < r.stage_names.size(); ++k) stages.push_back({{"name", r.stage_names[k]}, {"reached", r.stage_counts[k]}});
  const long successes = std::count(r.successes.begin(), r.successes.end(), true);
  const auto ci = wilson_interval(successes, static_cast<long>(r.successes.size()));
  const auto optional_seed = [](const std::optional<std::uint64_t>& s) { return s ? nlohmann::json(*s) : nlohmann::json(); };
  return {{"task", task},
          {"method", r.method},
          {"start_set", start_set_name(context.starts)},
          {"object", context.object},
          {"demo_seed", optional_seed(context.demo_seed)},
          {"training_seed", optional_seed(r.training_seed)},
          {"episodes_trained", r.episodes_trained},
          {"evaluations", r.measures.size()},
          {"successes", successes},
          {"successes_ci95", {ci[0], ci[1]}},
          {"measure_mean", mean},
          {"measure_std", std::sqrt(var)},
          {"measure_unit", unit},
          {"area_scale", context.area_scale},
          {"object_offset", context.offset},
          {"ik_not_converged", ik},
          {"refused_commands", refused},
          {"checkpoint", !r.training_seed ? "" : is_bc_method_name(r.method) ? "last" : context.checkpoint},  // a BC run keeps its last
          {"correction_m", r.correction_m ? nlohmann::json{r.correction_m->x(), r.correction_m->y(), r.correction_m->z()} : nlohmann::json()},
          {"grid_episodes", r.grid_episodes},
          {"stages", stages}};
}

/// eval.csv: one row per method and configuration.
[[nodiscard]] inline std::string evaluation_csv(const std::string& task, StartSet starts, const std::vector<MethodResult>& results) {
  std::ostringstream csv;
  csv << "task,method,start_set,config,seed,success,measure,ik_not_converged,refused,stages_reached\n";
  for (const MethodResult& r : results)
    for (std::size_t i = 0; i < r.measures.size(); ++i)
      csv << task << ',' << r.method << ',' << start_set_name(starts) << ',' << i << ',' << r.seeds[i] << ',' << r.successes[i] << ',' << r.measures[i] << ','
          << r.ik_not_converged[i] << ',' << r.refused[i] << ',' << r.stages_reached[i] << "\n";
  return csv.str();
}

/// Progress lines of an evaluation: the time estimate after its first episode, per-episode lines
/// when verbose.
struct EvaluationProgress {
  long total = 0;  ///< episodes of the whole evaluation
  bool verbose = false;
  std::ostream* out = nullptr;
  long played = 0;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
};

/// Plays r.method from every start of the protocol (request.starts' starts 0 .. configs-1,
/// evaluation_start) with play(objects, what) -> Episode (the session's run with the method's
/// policy, or any other player of the session's episodes) and records each episode in r as
/// hudor-eval's rows and files count it. Returns false when a signal stopped it.
template <class Env, class Judge, class Play>
[[nodiscard]] bool evaluate_method(TaskSession<Env, Judge>& session, const EvaluationRequest& request, MethodResult& r, Play&& play,
                                   EvaluationProgress& progress) {
  const std::string task = session.description().task;
  const std::string unit = session.description().success_unit;
  for (int i = 0; i < request.configs; ++i) {
    if (stop_requested()) return false;
    const Start episode_start = evaluation_start(request.starts, i);
    const auto objects = session.sample_objects(episode_start, request.area_scale);
    const std::string what = r.method + " configuration " + std::to_string(i);
    const auto episode = play(objects, what);
    r.seeds.push_back(episode_start.seed);
    r.measures.push_back(episode.result.measure);
    r.successes.push_back(episode.result.success);
    r.ik_not_converged.push_back(episode.rollout.ik_not_converged);
    r.refused.push_back(static_cast<long>(episode.rollout.refusals.size()));
    if (r.stage_names.empty())
      for (const sim::Stage& stage : episode.result.stages) {
        r.stage_names.push_back(stage.name);
        r.stage_counts.push_back(0);
      }
    std::string reached;
    for (std::size_t k = 0; k < episode.result.stages.size(); ++k) {
      if (!episode.result.stages[k].reached) continue;
      if (k < r.stage_counts.size()) ++r.stage_counts[k];
      reached += (reached.empty() ? "" : "+") + episode.result.stages[k].name;
    }
    r.stages_reached.push_back(reached);
    if (request.out_dir) r.steps_rows += step_csv_rows(task, r.method, i, episode);
    ++progress.played;
    if (progress.out == nullptr) continue;
    std::ostream& out = *progress.out;
    const double elapsed = pipeline::seconds_since(progress.start);
    if (progress.played == 1 && progress.total > 1)
      out << "hudor-eval [" << task << "]: the first episode took " << std::fixed << std::setprecision(1) << elapsed << std::defaultfloat
          << " s: about " << pipeline::format_duration(elapsed * static_cast<double>(progress.total)) << " for all " << progress.total << "\n";
    if (progress.verbose)
      out << "hudor-eval [" << task << "/" << r.method << "] configuration " << i + 1 << "/" << request.configs << ": "
          << (episode.result.success ? "success" : "failure") << " (" << std::fixed << std::setprecision(2) << episode.result.measure << " "
          << unit << ")  ETA "
          << pipeline::format_duration(elapsed / static_cast<double>(progress.played) * static_cast<double>(progress.total - progress.played))
          << std::defaultfloat << "\n";
  }
  return true;
}

/// Plays every method from every start (progress and a time estimate after the first episode on
/// progress, per-episode lines when verbose); `constant` is the constant method's correction
/// (needed when it is among the methods), `bc` the BC methods' runs (load_bc_methods; needed when
/// one is among them). Returns nullopt when a signal stopped it.
template <class Env, class Judge, class Robot = typename Env::Robot>
[[nodiscard]] std::optional<std::vector<MethodResult>> evaluate(TaskSession<Env, Judge>& session, const EvaluationRequest& request,
                                                                const std::vector<std::unique_ptr<pipeline::ResidualTrainer<Robot::num_tips>>>& trainers,
                                                                bool verbose, std::ostream& progress, const ConstantCorrection* constant = nullptr,
                                                                const std::vector<std::unique_ptr<BcMethod>>* bc = nullptr) {
  EvaluationProgress p;
  p.total = static_cast<long>(request.methods.size()) * request.configs;
  p.verbose = verbose;
  p.out = &progress;
  progress << "hudor-eval [" << session.description().task << "]: " << request.methods.size() << " methods x " << request.configs
           << " starts = " << p.total << " episodes\n";
  std::vector<MethodResult> results;
  for (std::size_t m = 0; m < request.methods.size(); ++m) {
    MethodResult r;
    r.method = request.methods[m];
    pipeline::ResidualTrainer<Robot::num_tips>* trainer = trainers[m].get();
    if (trainer) r.episodes_trained = trainer->episodes_done();
    // A training run's base correction (RunConfig::base_correction_m), played below its residual.
    TipPositions<Robot> base = TipPositions<Robot>::Zero();
    if (trainer && request.runs) {
      const RunConfig run = RunConfig::read(*request.runs / r.method / "run.json");
      r.training_seed = run.seed;
      r.correction_m = run.base_correction_m;
      r.grid_episodes = run.base_correction_episodes;
      base = base_correction(session, run);
    }
    // A BC method: its policy commands the fingertip targets (the same offset, IK and safety layer).
    std::optional<BcTargetPolicy<Env>> bc_policy;
    if (is_bc_method_name(r.method)) {
      if (!bc || !(*bc)[m]) throw ExperimentError("evaluate: the BC method " + r.method + " needs its run (load_bc_methods)");
      BcMethod& run = *(*bc)[m];
      r.episodes_trained = run.epochs_done;
      r.training_seed = run.run.config.seed;
      bc_policy.emplace(*run.learner, session.environment(), run.run.config.points, run.run.config.seed + 7919);
    }
    // The constant method: the replay plus the grid correction, on the mask's axes (gap_diagnostic.hpp).
    TipPositions<Robot> correction = TipPositions<Robot>::Zero();
    if (r.method == "constant") {
      if (!constant) throw ExperimentError("evaluate: the constant method needs its correction (read_constant_correction)");
      r.correction_m = constant->correction_m;
      r.episodes_trained = constant->episodes;
      r.grid_episodes = constant->episodes;
      correction = masked_correction<Robot::num_tips>(constant->correction_m, session.exploration_mask());
    }
    const auto play = [&](const std::vector<env::ObjectPose>& objects, const std::string& what) {
      return trainer ? session.run(objects, &trainer->policy(), pipeline::ResidualMode::eval, request.offset, what, base)
                     : session.run(objects, nullptr, pipeline::ResidualMode::replay, request.offset, what, correction,
                                   bc_policy ? &*bc_policy : nullptr);
    };
    if (!evaluate_method(session, request, r, play, p)) return std::nullopt;
    results.push_back(std::move(r));
  }
  return results;
}

/// Writes eval.csv, steps.csv and the JSON rows (those asked for), all or none: a failed write (a
/// full disk) leaves every earlier output as it was.
template <RobotModel Robot>
void write_evaluation_outputs(const EvaluationRequest& request, const std::string& task, const std::vector<MethodResult>& results,
                                     const std::vector<nlohmann::json>& rows) {
  std::vector<std::pair<std::filesystem::path, std::string>> files;
  if (request.out_dir) {
    create_folder<ExperimentError>(*request.out_dir, "--out");
    files.emplace_back(*request.out_dir / "eval.csv", evaluation_csv(task, request.starts, results));
    std::string steps = step_csv_header<Robot>();
    for (const MethodResult& r : results) steps += r.steps_rows;
    files.emplace_back(*request.out_dir / "steps.csv", std::move(steps));
  }
  if (request.json_out) {
    std::string text;
    for (const nlohmann::json& row : rows) text += row.dump() + "\n";
    files.emplace_back(*request.json_out, std::move(text));
  }
  write_files_atomically<ExperimentError>(files);
}

}  // namespace hudor::experiment
