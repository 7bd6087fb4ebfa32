// hudor-bc-train --demos DIR... --out DIR [--model vqbet|pointcloud] [--reference DIR] [--epochs N] [--steps-per-epoch K] [--vqvae-steps V]
//                [--batch B] [--points P] [--seed S] [--resume] [--force] [--grid G] [--tasks DIR] [--robot URDF] [--quiet]
// The paper's offline baselines (Table I): VQ-BeT on the tracked object's centroid and motion and
// the robot's fingertips, predicting the next fingertip targets (--model vqbet), or the same policy
// with a PointNet over each step's 5,000-point cloud of the simulator's depth (--model pointcloud),
// trained on simulated human demonstrations (hudor-make-demo folders, retargeted to the robot's
// fingertip targets and replayed in the task's scene; experiment/bc_training.hpp). --reference
// (default: the first --demos) is the demonstration whose object's place the policy's frame is
// relative to: hudor-eval plays the policy with it as --demo, shifted by the detected object's
// offset as every method. Writes to --out: run.json (the settings and the hashes
// of the task file, the robot and every demonstration), train_log.csv (one row an epoch of
// --steps-per-epoch training steps: the mean losses), checkpoint.bin (after every epoch; --resume
// continues from it, also after a kill) and loss.png. A folder that holds a run is replaced only
// with --force. SIGINT/SIGTERM stop it after the running epoch (exit status 130/143).

#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "hudor/core/app_main.hpp"
#include "hudor/core/cleanup.hpp"
#include "hudor/core/files.hpp"
#include "hudor/experiment/bc_training.hpp"
#include "hudor/experiment/session_options.hpp"
#include "hudor/robots/hand_traits.hpp"
#include "hudor/robots/jaco_allegro.hpp"

namespace {

using Robot = hudor::robots::JacoAllegro;
namespace ex = hudor::experiment;

constexpr const char* k_usage =
    "usage: hudor-bc-train --demos DIR... --out DIR [--model vqbet|pointcloud] [--reference DIR] [--epochs N] [--steps-per-epoch K] [--vqvae-steps V] [--batch B]"
    " [--points P] [--seed S] [--resume] [--force] [--grid G] [--tasks DIR] [--robot URDF] [--quiet]";

int run(int argc, char** argv) {
  const hudor::Arguments args(argc, argv, {"--out", "--model", "--reference", "--epochs", "--steps-per-epoch", "--vqvae-steps", "--batch", "--points", "--seed", "--grid", "--tasks", "--robot"},
                              {"--resume", "--force", "--quiet"}, {"--demos"});
  ex::BcTrainingRequest request;
  request.out = args.required("--out");
  std::vector<std::filesystem::path> demos;
  for (const std::string& d : args.required_list("--demos")) {
    if (!std::filesystem::is_directory(d)) throw hudor::ArgumentError("--demos '" + d + "' is not a directory");
    demos.emplace_back(d);
  }
  const std::filesystem::path reference = args.text("--reference", demos.front().string());
  if (!std::filesystem::is_directory(reference)) throw hudor::ArgumentError("--reference '" + reference.string() + "' is not a directory");
  ex::BcTrainingConfig& c = request.config;
  c.model = *ex::parse_bc_model(args.choice("--model", "vqbet", {"vqbet", "pointcloud"}));
  c.epochs = args.integer("--epochs", c.epochs, 1, hudor::SizeBounds::episodes);
  c.steps_per_epoch = args.integer("--steps-per-epoch", c.steps_per_epoch, 1, 100000);
  c.vqvae_steps = args.integer("--vqvae-steps", c.vqvae_steps, 1, 1000000);
  c.batch_size = args.integer("--batch", c.batch(), 1, 1024);
  c.points = args.integer("--points", c.points, 1, 100000);
  c.seed = args.unsigned_integer("--seed", 0);
  c.validate();
  request.resume = args.has("--resume");
  request.force = args.has("--force");
  if (request.resume && request.force) throw hudor::ArgumentError("--resume and --force exclude each other (continue the run, or start it over)");
  request.quiet = args.has("--quiet");
  ex::check_bc_run_folder(request);  // before the demonstrations' replays
  for (const auto& d : demos) hudor::check_output_not_input<ex::ExperimentError>(request.out, "--out", d, "--demos");

  const hudor::ScratchDirectory scratch("hudor-bc-train");
  const ex::TaskSessionOptions base = ex::session_options_without_demo(args, HUDOR_SOURCE_DIR, scratch.path());
  const hudor::FolderLock lock(request.out, "--out");  // one writer per run folder, for the whole run
  const ex::BcData data = ex::record_bc_demonstrations<Robot>(base, reference, demos, c.model, c.points, c.seed, std::cerr);
  const std::string name = data.identity.task + "/bc_" + ex::bc_model_name(c.model);
  const ex::BcTrainingOutcome outcome = ex::train_bc<Robot::num_tips>(request, ex::bc_run_json(c, data.identity), data.data, name, std::cerr);
  if (outcome.stopped_by_signal != 0) {
    std::cerr << "hudor-bc-train: " << name << ": stopped by signal " << outcome.stopped_by_signal << " after epoch " << outcome.epochs_done
              << "; checkpoint and log are consistent, --resume continues\n";
    return hudor::ExitStatus::stopped(outcome.stopped_by_signal);
  }
  std::cout << "hudor-bc-train: " << name << ": " << outcome.epochs_done << " epochs (demonstrations replayed in " << data.seconds << " s, training "
            << outcome.train_s << " s) -> " << (request.out / ex::BcRunFiles::checkpoint).string() << ", " << (request.out / ex::BcRunFiles::log).string()
            << ", " << (request.out / ex::BcRunFiles::plot).string() << "\n";
  return hudor::ExitStatus::ok;
}

}  // namespace

int main(int argc, char** argv) { return hudor::run_main("hudor-bc-train", k_usage, argc, argv, run, hudor::Signals::stop_at_safe_point); }
