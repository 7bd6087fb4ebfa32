// hudor-retarget --demo DIR --calibration FILE --out FILE [options]
// A recorded demonstration (docs/demonstration_format.md) -> the JACO + Allegro joint trajectory
// and its per-step fingertip residuals (CSV; columns in hudor/retarget/ik_demonstration.hpp).

#include <cstdlib>
#include <iostream>
#include <string>

#include "hudor/retarget/gradient_descent_ik.hpp"
#include "hudor/retarget/ik_demonstration.hpp"
#include "hudor/robots/jaco_allegro.hpp"

namespace {

using Robot = hudor::robots::JacoAllegro;
namespace rt = hudor::retarget;

constexpr const char* k_usage =
    "usage: hudor-retarget --demo DIR --calibration FILE --out FILE [--solver dls|gd] [--rate-hz HZ]\n"
    "                      [--interpolation linear|nearest] [--velocity-scale S] [--enforce-velocity]";

[[noreturn]] void usage_error(const std::string& message) {
  std::cerr << "hudor-retarget: " << message << "\n" << k_usage << "\n";
  std::exit(2);
}

double positive_number(const std::string& flag, const std::string& value) {
  try {
    std::size_t used = 0;
    const double v = std::stod(value, &used);
    if (used == value.size() && v > 0 && std::isfinite(v)) return v;
  } catch (const std::logic_error&) {
  }
  usage_error(flag + ": '" + value + "' is not a positive number");
}

}  // namespace

int main(int argc, char** argv) {
  std::string demo_dir, calibration_file, out_file, solver = "dls";
  rt::DemonstrationRetargetOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::cout << k_usage << "\n";
      return 0;
    }
    if (arg == "--enforce-velocity") {
      options.trajectory.enforce_velocity_limits = true;
      continue;
    }
    if (i + 1 >= argc) usage_error("missing value after " + arg);
    const std::string value = argv[++i];
    if (arg == "--demo") {
      demo_dir = value;
    } else if (arg == "--calibration") {
      calibration_file = value;
    } else if (arg == "--out") {
      out_file = value;
    } else if (arg == "--solver") {
      if (value != "dls" && value != "gd") usage_error("--solver: '" + value + "' is neither dls nor gd");
      solver = value;
    } else if (arg == "--rate-hz") {
      options.alignment.rate_hz = positive_number(arg, value);
    } else if (arg == "--interpolation") {
      if (value != "linear" && value != "nearest") usage_error("--interpolation: '" + value + "' is neither linear nor nearest");
      options.alignment.interpolation = value == "linear" ? rt::Interpolation::linear : rt::Interpolation::nearest;
    } else if (arg == "--velocity-scale") {
      options.trajectory.velocity_limit_scale = positive_number(arg, value);
    } else {
      usage_error("unknown argument '" + arg + "'");
    }
  }
  if (demo_dir.empty()) usage_error("--demo is required");
  if (calibration_file.empty()) usage_error("--calibration is required");
  if (out_file.empty()) usage_error("--out is required");

  try {
    const rt::Demonstration demo = rt::load_demonstration(demo_dir);
    const rt::Calibration calibration = rt::load_calibration(calibration_file);
    const auto result = solver == "dls"
                            ? rt::retarget_demonstration<Robot>(demo, calibration, rt::DampedLeastSquaresIk<Robot>(), options)
                            : rt::retarget_demonstration<Robot>(demo, calibration, rt::GradientDescentIk<Robot>(), options);
    rt::write_joint_trajectory_csv(out_file, result);
    int converged = 0, velocity_flagged = 0;
    double worst = 0;
    for (const auto& f : result.frames) {
      converged += f.ik_status == rt::IkStatus::converged;
      velocity_flagged += !f.velocity_ok;
      worst = std::max(worst, f.residual_m);
    }
    std::cerr << "hudor-retarget: " << result.frames.size() << " steps, " << converged << " converged, "
              << velocity_flagged << " over the velocity limits, largest fingertip residual " << 1e3 * worst
              << " mm -> " << out_file << "\n";
  } catch (const hudor::Error& e) {
    std::cerr << "hudor-retarget: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "hudor-retarget: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
