// hudor-retarget --demo DIR --calibration FILE --out FILE [--force] [options]
// A recorded demonstration (docs/demonstration_format.md) -> the JACO + Allegro joint trajectory
// and its per-step fingertip residuals (CSV, written atomically; columns in
// hudor/retarget/ik_demonstration.hpp). Exit status 0 when at least one step's IK converged, 3 when
// none did (the CSV is still written, for diagnosis), 1 for unusable input, 2 for a bad command line.

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <string>

#include "hudor/core/app_main.hpp"
#include "hudor/retarget/gradient_descent_ik.hpp"
#include "hudor/retarget/ik_demonstration.hpp"
#include "hudor/robots/jaco_allegro.hpp"
#include "hudor/robots/hand_traits.hpp"

namespace {

using Robot = hudor::robots::JacoAllegro;
namespace rt = hudor::retarget;

constexpr const char* k_usage =
    "usage: hudor-retarget --demo DIR --calibration FILE --out FILE [--solver dls|gd] [--rate-hz HZ]\n"
    "                      [--interpolation linear|nearest] [--velocity-scale S] [--enforce-velocity] [--force]\n"
    "  --rate-hz HZ        control rate of the trajectory (default 5, at most 1000)\n"
    "  --velocity-scale S  fraction (0, 1] of the velocity limits a step may use (default 1)\n"
    "  --force             replace an existing --out (never a file of --demo or the --calibration)\n"
    "exit status: 0 some steps converged, 3 none did, 1 unusable input, 2 bad command line";

int run(int argc, char** argv) {
  const hudor::Arguments args(argc, argv, {"--demo", "--calibration", "--out", "--solver", "--rate-hz", "--interpolation", "--velocity-scale"},
                           {"--enforce-velocity", "--force"});
  const std::string demo_dir = args.required("--demo"), calibration_file = args.required("--calibration"), out_file = args.required("--out");
  const std::string solver = args.choice("--solver", "dls", {"dls", "gd"});
  rt::DemonstrationRetargetOptions options;
  options.trajectory.enforce_velocity_limits = args.has("--enforce-velocity");
  options.alignment.rate_hz = args.positive_at_most("--rate-hz", options.alignment.rate_hz, hudor::SizeBounds::rate_hz);
  options.alignment.interpolation =
      args.choice("--interpolation", "linear", {"linear", "nearest"}) == "linear" ? rt::Interpolation::linear : rt::Interpolation::nearest;
  options.trajectory.velocity_limit_scale = args.positive_at_most("--velocity-scale", 1.0, 1.0);
  hudor::check_writable_file<rt::RetargetError>(out_file, "--out");
  hudor::check_output_not_input<rt::RetargetError>(out_file, "--out", demo_dir, "--demo");
  hudor::check_output_not_input<rt::RetargetError>(out_file, "--out", calibration_file, "--calibration");
  std::error_code ec;
  if (!args.has("--force") && std::filesystem::exists(out_file, ec))
    throw rt::RetargetError("--out '" + out_file + "' exists: pass --force to replace it, or choose another output");

  const rt::Demonstration demo = rt::load_demonstration(demo_dir);
  const rt::Calibration calibration = rt::load_calibration(calibration_file);
  const auto result = solver == "dls" ? rt::retarget_demonstration<Robot>(demo, calibration, rt::DampedLeastSquaresIk<Robot>(), options)
                                      : rt::retarget_demonstration<Robot>(demo, calibration, rt::GradientDescentIk<Robot>(), options);
  rt::write_joint_trajectory_csv(out_file, result);
  int converged = 0, velocity_flagged = 0;
  double worst = 0;
  for (const auto& f : result.frames) {
    converged += f.ik_status == rt::IkStatus::converged;
    velocity_flagged += !f.velocity_ok;
    worst = std::max(worst, f.residual_m);
  }
  std::cerr << "hudor-retarget: " << result.frames.size() << " steps, " << converged << " converged, " << velocity_flagged
            << " over the velocity limits, largest fingertip residual " << 1e3 * worst << " mm -> " << out_file << "\n";
  if (converged == 0) {
    std::cerr << "hudor-retarget: no step's IK converged: the trajectory does not reach the demonstration (check the calibration)\n";
    return hudor::ExitStatus::nothing_converged;
  }
  return hudor::ExitStatus::ok;
}

}  // namespace

int main(int argc, char** argv) { return hudor::run_main("hudor-retarget", k_usage, argc, argv, run); }
