// hudor-eval --demo DIR [--runs DIR] [--methods replay,constant,hudor,hudor_held,point_ot,image_ot,bc_1,bc_30,pointcloud_bc] [--starts test|dev] [--configs N]
//            [--checkpoint best|last] [--area-scale S] [--no-offset] [--object FILE] [--json] [--json-out FILE] [--out DIR] [--force] [--grid G] [--tasks DIR] [--robot URDF]
//            [--env sim|ros] [--calibration FILE] [--operator prompt|topic] [--operator-timeout S]
// In the task's MuJoCo scene (--env sim, judged by its ground truth) or on the robot through the ROS
// bridge (--env ros, judged by the operator; docs/real_robot.md): the same protocol on both.
// The paper's protocol: N (30) initial object configurations drawn over the task's area (scaled
// by --area-scale about its centre) from the test set's starts 0..N-1 (seeds 5000000.., read by
// no other app; experiment/start_sets.hpp) or, with --starts dev, the dev set's (for choices), each played
// once by every method: the open-loop replay (replay), the replay plus the constant correction with
// the highest HuDOR reward on hudor-gap's dev grid (constant: RUNS/constant/gap.json, written by
// hudor-gap --starts N --out; its grid's episodes are its budget), and the residual policy that
// hudor-train left in RUNS/<method>/ (hudor, point_ot, image_ot, or with _held the held variant: its
// actor's mean action, no exploration; its run.json must name that reward and policy, the task and
// this demonstration): best_checkpoint.bin (the policy at the end of its best window of
// training rewards, best.json) or, with --checkpoint last, checkpoint.bin; and the offline
// behaviour-cloning baselines that hudor-bc-train left in RUNS/bc_1, RUNS/bc_30 (VQ-BeT on 1 and 30
// demonstrations) and RUNS/pointcloud_bc (its checkpoint.bin; the run's reference demonstration must
// be --demo), which command the fingertip targets themselves, shifted by the same detected-object
// offset, through the same IK and safety layer. Prints a table like the
// paper's Tables I and II with the staged results of Table III (how many starts reached each stage
// of the task, e.g. bread reached / picked / held), or with --json one object a row:
//   {"task", "method", "start_set", "demo_seed", "training_seed", "episodes_trained", "evaluations", "successes",
//    "successes_ci95": [lo, hi] (Wilson, fractions), "measure_mean", "measure_std", "stages": [{"name", "reached"}], ...}
// --object FILE swaps the robot's object for a new one (a task file of tasks/new_objects/, the
// paper's Fig. 5): the scene, the rollouts' tracking mask and the success test are that file's; the
// human video, the runs and the demonstration stay the task's (the policies are not retrained). The
// rows' "object" is the file's variant ("" without --object).
// --out DIR also writes eval.csv (one row per method and configuration) and steps.csv (every step of
// every episode: the object's ground-truth motion, the residual, the measured fingertips);
// --json-out FILE writes the JSON rows to FILE beside the table. Existing outputs are replaced only
// with --force; they are written when every episode has run (a signal stops it and writes nothing).

#include <algorithm>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "hudor/core/cleanup.hpp"
#include "hudor/core/files.hpp"
#include "hudor/core/app_main.hpp"
#include "hudor/experiment/evaluation.hpp"
#include "hudor/experiment/session_options.hpp"
#include "hudor/experiment/sim_session.hpp"
#include "hudor/robots/jaco_allegro.hpp"
#include "hudor/robots/hand_traits.hpp"
#if HUDOR_WITH_ROS
#include "hudor/experiment/ros_session.hpp"
#endif

// The robot the app is built for: the JACO + Allegro; a test builds it for another model too
// (HUDOR_APP_ROBOT, declared in HUDOR_APP_ROBOT_HEADER: tests/apps/CMakeLists.txt's gripper builds).
#ifdef HUDOR_APP_ROBOT
#include HUDOR_APP_ROBOT_HEADER
#else
#define HUDOR_APP_ROBOT hudor::robots::JacoAllegro
#endif

namespace {

using Robot = HUDOR_APP_ROBOT;

namespace ex = hudor::experiment;

constexpr const char* k_usage =
    "usage: hudor-eval --demo DIR [--runs DIR] [--methods replay,constant,hudor,hudor_held,point_ot,image_ot,bc_1,bc_30,pointcloud_bc] [--starts test|dev] [--configs N] [--checkpoint best|last] [--area-scale S]"
    " [--no-offset] [--object FILE] [--json] [--json-out FILE] [--out DIR] [--force] [--grid G] [--tasks DIR] [--robot URDF]"
    " [--env sim|ros] [--calibration FILE] [--operator prompt|topic] [--operator-timeout S]";

std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, sep)) out.push_back(item);
  return out;
}

template <class Session>
int evaluate_in(Session& session, const ex::TaskSessionOptions& options, const ex::EvaluationRequest& request, bool json);

int run(int argc, char** argv) {
  const hudor::Arguments args(argc, argv, {"--demo", "--runs", "--methods", "--starts", "--configs", "--checkpoint", "--area-scale", "--object", "--out", "--json-out", "--grid", "--tasks", "--robot",
                                           "--env", "--calibration", "--operator", "--operator-timeout"},
                           {"--no-offset", "--json", "--force"});
  ex::EvaluationRequest request;
  const std::string methods = args.text("--methods", "replay,hudor,point_ot,image_ot");
  request.methods = split(methods, ',');
  if (request.methods.empty() || methods.back() == ',') throw hudor::ArgumentError("--methods '" + methods + "' names no method (give replay,hudor,point_ot,image_ot or some of them)");
  for (std::size_t i = 0; i < request.methods.size(); ++i) {
    const std::string& m = request.methods[i];
    if (m.empty()) throw hudor::ArgumentError("--methods '" + methods + "': method " + std::to_string(i + 1) + " is empty");
    if (!ex::is_method_name(m))
      throw hudor::ArgumentError("option --methods: '" + m + "' is not replay, constant, hudor, point_ot, image_ot, one of these three with _held, bc_1, bc_30 or pointcloud_bc");
    for (std::size_t k = 0; k < i; ++k)
      if (request.methods[k] == m) throw hudor::ArgumentError("--methods '" + methods + "': '" + m + "' is given twice");
  }
  if (const auto runs = args.get("--runs")) request.runs = *runs;
  for (const std::string& m : request.methods)
    if (m != "replay" && !request.runs) throw hudor::ArgumentError("--runs is required for the methods other than replay");
  request.starts = *ex::parse_evaluation_start_set(args.choice("--starts", "test", {"test", "dev"}));
  request.configs = args.integer("--configs", 30, 1, hudor::SizeBounds::configs);
  request.checkpoint = args.choice("--checkpoint", "best", {"best", "last"});
  request.area_scale = args.positive_at_most("--area-scale", 1.0, hudor::SizeBounds::area_scale);
  request.offset = !args.has("--no-offset");
  request.force = args.has("--force");
  if (const auto out = args.get("--out")) request.out_dir = *out;
  if (const auto file = args.get("--json-out")) request.json_out = *file;
  const bool json = args.has("--json");
  const std::string environment = args.choice("--env", "sim", {"sim", "ros"});
  if (environment == "sim")
    for (const char* option : {"--calibration", "--operator", "--operator-timeout"})
      if (args.has(option)) throw hudor::ArgumentError(std::string("option ") + option + ": only with --env ros");

  const hudor::ScratchDirectory scratch("hudor-eval");
  ex::TaskSessionOptions options = ex::session_options(args, HUDOR_SOURCE_DIR, scratch.path());
  if (const auto object = args.get("--object")) {
    if (!std::filesystem::is_regular_file(*object)) throw hudor::ArgumentError("--object '" + *object + "' is not a file");
    options.object_file = *object;
  }
  options.render_depth = std::find(request.methods.begin(), request.methods.end(), "pointcloud_bc") != request.methods.end();
  if (options.render_depth && environment == "ros")
    throw hudor::ArgumentError("--methods pointcloud_bc: its point clouds come from the simulator's depth images; --env ros has none");
  request.robot_hash = ex::file_hash(options.robot_urdf);
  ex::check_evaluation_outputs(request, ex::evaluation_inputs(request, options));  // before any work
  std::optional<hudor::FolderLock> lock;  // one writer per --out folder, for the whole evaluation
  if (request.out_dir) lock.emplace(*request.out_dir, "--out");
  if (environment == "ros") {
#if HUDOR_WITH_ROS
    auto session = ex::make_ros_session<Robot>(options, ex::robot_session_options(args));
    return evaluate_in(session, options, request, json);
#else
    throw hudor::ArgumentError("--env ros: this build has no ROS bridge (hudor::ros: ROS 1 was not found, scripts/deps.sh)");
#endif
  }
  auto session = ex::make_sim_session<Robot>(options);
  return evaluate_in(session, options, request, json);
}

/// The protocol in session (the simulator's or the robot's), its table or JSON rows printed.
template <class Session>
int evaluate_in(Session& session, const ex::TaskSessionOptions& options, const ex::EvaluationRequest& request, bool json) {
  const std::string demo_hash = ex::demonstration_hash(options.demo_dir, session.demonstration());
  const auto trainers = ex::load_methods(session, request, demo_hash);
  auto bc_methods = ex::load_bc_methods(session, request, demo_hash);
  std::optional<ex::ConstantCorrection> constant;
  if (std::find(request.methods.begin(), request.methods.end(), "constant") != request.methods.end())
    constant = ex::read_constant_correction(ex::constant_correction_file(*request.runs), session.description().task, demo_hash);
  const auto results = ex::evaluate(session, request, trainers, !json, std::cerr, constant ? &*constant : nullptr, &bc_methods);
  if (!results) {
    std::cerr << "hudor-eval: stopped by signal " << hudor::stop_signal() << " before the end; nothing written\n";
    return hudor::ExitStatus::stopped(hudor::stop_signal());
  }

  const std::string task = session.description().task;
  const std::string unit = session.description().success_unit;
  std::vector<nlohmann::json> rows;
  const ex::EvaluationContext context{request.starts, ex::simulated_demo_seed(options.demo_dir), request.area_scale, request.offset, request.checkpoint,
                                      session.description().variant};
  for (const ex::MethodResult& r : *results) rows.push_back(ex::summary_row(task, unit, r, context));
  ex::write_evaluation_outputs<Robot>(request, task, *results, rows);
  if (json) {
    for (const nlohmann::json& row : rows) std::cout << row.dump() << "\n";
    return hudor::ExitStatus::ok;
  }
  const ex::Start first = ex::evaluation_start(request.starts, 0), last = ex::evaluation_start(request.starts, request.configs - 1);
  std::cout << "\n" << task << (options.object_file.empty() ? std::string() : " with the new object '" + session.description().variant + "'") << ": " << request.configs << " initial configurations (" << ex::start_set_name(request.starts) << " starts, seeds "
            << first.seed << ".." << last.seed << ", area x" << request.area_scale
            << (request.offset ? ", object offset applied" : ", no offset") << ")\n"
            << std::left << std::setw(10) << "method" << std::right << std::setw(10) << "trained" << std::setw(12) << "successes"
            << std::setw(14) << "95 % (Wilson)" << std::setw(22) << ("measure (" + unit + ")") << "   stages\n";
  for (const nlohmann::json& row : rows) {
    std::ostringstream measure;
    measure << std::fixed << std::setprecision(2) << row["measure_mean"].get<double>() << " +- " << row["measure_std"].get<double>();
    std::ostringstream ci;
    ci << std::fixed << std::setprecision(0) << "[" << 100 * row["successes_ci95"][0].get<double>() << ", " << 100 * row["successes_ci95"][1].get<double>()
       << "] %";
    std::cout << std::left << std::setw(10) << row["method"].get<std::string>() << std::right << std::setw(10) << row["episodes_trained"].get<int>()
              << std::setw(12) << (std::to_string(row["successes"].get<int>()) + "/" + std::to_string(row["evaluations"].get<int>()))
              << std::setw(14) << ci.str() << std::setw(22) << measure.str() << "  ";
    const nlohmann::json& stages = row["stages"];
    for (std::size_t k = 0; k < stages.size(); ++k)
      std::cout << " " << stages[k]["name"].get<std::string>() << " " << stages[k]["reached"].get<int>() << "/" << row["evaluations"].get<int>()
                << (k + 1 < stages.size() ? "," : "");
    std::cout << "\n";
  }
  return hudor::ExitStatus::ok;
}

}  // namespace

int main(int argc, char** argv) { return hudor::run_main("hudor-eval", k_usage, argc, argv, run, hudor::Signals::stop_at_safe_point); }
