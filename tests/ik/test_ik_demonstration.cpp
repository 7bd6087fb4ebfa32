// A demonstration folder -> joint trajectory (retarget_demonstration, the CSV, the CLI
// hudor-retarget), on a synthetic demonstration made from the robot's own fingertips.

#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "hudor/retarget/ik_demonstration.hpp"
#include "hudor/robots/jaco_allegro.hpp"
#include "hudor/robots/hand_traits.hpp"
#include "hudor_test_support.hpp"

using hudor::Configuration;
using hudor::robots::JacoAllegro;
namespace rt = hudor::retarget;
namespace fs = std::filesystem;

namespace {

Eigen::Isometry3d pose(double angle, const Eigen::Vector3d& axis, const Eigen::Vector3d& t) {
  Eigen::Isometry3d h = Eigen::Isometry3d::Identity();
  h.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  h.translation() = t;
  return h;
}

// The fingertips of a smooth JACO + Allegro motion (60 Hz, 4 s), seen from a headset placed by a
// known calibration; camera frames at 30 Hz on the same clock; the pinch from 0.5 s to 3.5 s.
struct Synthetic {
  rt::Demonstration demo;
  std::vector<double> time_s;
  std::vector<Configuration<JacoAllegro>> q;
};

Synthetic synthetic_demonstration() {
  Synthetic s;
  s.demo.task = "synthetic";
  s.demo.calibration.H_OW = pose(0.4, {0.2, 1, 0.1}, {0.3, -0.2, 1.1});
  s.demo.calibration.H_RW = pose(-0.7, {0, 0.1, 1}, {0.5, 0.4, 0.0});
  const Eigen::Isometry3d H_OR = rt::headset_to_robot<double>(s.demo.calibration.H_RW, s.demo.calibration.H_OW);
  const auto hand = rt::hand_joint_mask<JacoAllegro>();
  const Configuration<JacoAllegro> mid = hudor::mid_limits<JacoAllegro>();
  const int samples = 240;
  s.demo.fingertips.position_m.resize(12, samples);
  for (int k = 0; k < samples; ++k) {
    const double t = k / 60.0;
    Configuration<JacoAllegro> q;
    for (int j = 0; j < 22; ++j) q[j] = mid[j] + (hand[j] ? 0.2 : 0.3) * std::sin((hand[j] ? 0.8 : 0.1) * t + j);
    const Eigen::Matrix<double, 3, 4> tips_r = JacoAllegro::tip_positions(q);
    for (int f = 0; f < 4; ++f) s.demo.fingertips.position_m.block<3, 1>(3 * f, k) = H_OR.inverse() * Eigen::Vector3d(tips_r.col(f));
    s.demo.fingertips.time_s.push_back(t);
    s.time_s.push_back(t);
    s.q.push_back(q);
  }
  for (int k = 0; k < samples / 2; ++k) s.demo.frames.time_s.push_back(k / 30.0);
  s.demo.pinch = {0.5, 3.5};
  s.demo.intrinsics = {480, 480, 400, 400, 240, 240, {}};
  return s;
}

fs::path write_synthetic(const std::string& name, const Synthetic& s) {
  const fs::path dir = hudor::test::binary_dir() / "tests" / "ik" / name;
  fs::remove_all(dir);
  rt::write_demonstration(dir, s.demo);
  std::ofstream(dir / "video.mp4") << "";  // the frames are not read here
  rt::save_calibration(dir / "calibration_cli.json", s.demo.calibration);
  return dir;
}

rt::DemonstrationRetargetOptions nearest_options() {
  rt::DemonstrationRetargetOptions o;
  o.alignment.interpolation = rt::Interpolation::nearest;
  return o;
}

}  // namespace

TEST_CASE("demonstration retargeting: the robot's own fingertips come back within 0.1 mm at every 5 Hz step") {
  const Synthetic s = synthetic_demonstration();
  const fs::path dir = write_synthetic("retarget_roundtrip", s);
  const rt::Demonstration demo = rt::load_demonstration(dir);
  const auto result = rt::retarget_demonstration<JacoAllegro>(demo, demo.calibration,
                                                              rt::DampedLeastSquaresIk<JacoAllegro>(), nearest_options());
  // 0.5 s to 3.5 s at 5 Hz.
  REQUIRE(result.frames.size() >= 15);
  for (std::size_t k = 0; k < result.frames.size(); ++k) {
    const auto& f = result.frames[k];
    CHECK(f.ik_status == rt::IkStatus::converged);
    CHECK(f.residual_m <= 1e-4);
    // The targets in the robot frame are the FK of the motion at that time: the calibration chain.
    const std::size_t sample = static_cast<std::size_t>(std::lround(f.time_s * 60.0));
    const Eigen::Matrix<double, 3, 4> truth = JacoAllegro::tip_positions(s.q[sample]);
    CHECK((JacoAllegro::tip_positions(f.q) - truth).colwise().norm().maxCoeff() <= 1e-4 + 1e-9);
  }
}

TEST_CASE("joint trajectory CSV: a header naming every joint, one row per step, q round-trips exactly") {
  const Synthetic s = synthetic_demonstration();
  const fs::path dir = write_synthetic("retarget_csv", s);
  const rt::Demonstration demo = rt::load_demonstration(dir);
  const auto result = rt::retarget_demonstration<JacoAllegro>(demo, demo.calibration,
                                                              rt::DampedLeastSquaresIk<JacoAllegro>(), nearest_options());
  const fs::path csv = dir / "trajectory.csv";
  rt::write_joint_trajectory_csv(csv, result);
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  CHECK(header.rfind("step,time_s,frame,", 0) == 0);
  for (const auto& name : JacoAllegro::joint_names) {
    std::string column(",");  // built piecewise: GCC 12's -Wrestrict misfires on "," + std::string
    column += name;
    column += ',';
    CHECK(header.find(column) != std::string::npos);
  }
  CHECK(header.find("residual_thumb_tip_m") != std::string::npos);
  std::string line;
  std::size_t rows = 0;
  while (std::getline(in, line)) {
    std::stringstream fields(line);
    std::string cell;
    std::vector<std::string> cells;
    while (std::getline(fields, cell, ',')) cells.push_back(cell);
    if (line.back() == ',') cells.emplace_back();
    REQUIRE(cells.size() == 3 + 22 + 1 + 4 + 5);
    for (int j = 0; j < 22; ++j) CHECK(std::stod(cells[3 + j]) == result.frames[rows].q[j]);
    CHECK(cells[25] == std::string(rt::to_string(result.frames[rows].ik_status)));
    ++rows;
  }
  CHECK(rows == result.frames.size());
}

TEST_CASE("hudor-retarget: writes the trajectory, and bad input exits non-zero with the message") {
  const fs::path cli = hudor::test::binary_dir() / "examples" / "hudor_retarget" / "hudor-retarget";
  if (!fs::exists(cli)) HUDOR_SKIP("hudor-retarget is not built");
  const Synthetic s = synthetic_demonstration();
  const fs::path dir = write_synthetic("retarget_cli", s);
  const fs::path out = dir / "cli.csv", log = dir / "cli.log";
  const auto run = [&](const std::string& args) {
    const std::string command = "\"" + cli.string() + "\" " + args + " > \"" + log.string() + "\" 2>&1";
    const int status = std::system(command.c_str());
    std::ifstream in(log);
    std::stringstream text;
    text << in.rdbuf();
    return std::pair<int, std::string>(WEXITSTATUS(status), text.str());
  };
  const std::string good = "--demo \"" + dir.string() + "\" --calibration \"" + (dir / "calibration_cli.json").string() +
                           "\" --out \"" + out.string() + "\" --interpolation nearest";
  const auto [ok, ok_text] = run(good);
  INFO(ok_text);
  CHECK(ok == 0);
  CHECK(fs::exists(out));

  const auto [missing, missing_text] = run("--demo \"" + (dir / "nope").string() + "\" --calibration \"" +
                                           (dir / "calibration_cli.json").string() + "\" --out \"" + (dir / "missing.csv").string() + "\"");
  CHECK(missing != 0);  // a fresh --out: an existing one is refused first (issue 26), before any input is read
  CHECK(missing_text.find("nope") != std::string::npos);

  const auto [bad_flag, bad_flag_text] = run(good + " --rate-hz -3");
  CHECK(bad_flag == 2);
  CHECK(bad_flag_text.find("--rate-hz") != std::string::npos);

  const auto [no_out, no_out_text] = run("--demo \"" + dir.string() + "\" --calibration x.json");
  CHECK(no_out == 2);
  CHECK(no_out_text.find("--out is required") != std::string::npos);
}

TEST_CASE("hudor-retarget exits 3 when no step's IK converged, still writing the trajectory for diagnosis") {
  const fs::path cli = hudor::test::binary_dir() / "examples" / "hudor_retarget" / "hudor-retarget";
  if (!fs::exists(cli)) HUDOR_SKIP("hudor-retarget is not built");
  Synthetic s = synthetic_demonstration();
  const fs::path dir = write_synthetic("retarget_unreachable", s);
  // The robot's base calibrated 100 m away: no fingertip target is within reach.
  rt::Calibration far = s.demo.calibration;
  far.H_RW.translation() += Eigen::Vector3d(100.0, 0.0, 0.0);
  rt::save_calibration(dir / "far.json", far);
  const fs::path out = dir / "far.csv", log = dir / "far.log";
  const std::string command = "\"" + cli.string() + "\" --demo \"" + dir.string() + "\" --calibration \"" + (dir / "far.json").string() +
                              "\" --out \"" + out.string() + "\" > \"" + log.string() + "\" 2>&1";
  const int status = std::system(command.c_str());
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  INFO(text.str());
  CHECK(WEXITSTATUS(status) == 3);  // issue 14: it exited 0
  CHECK(text.str().find("0 converged") != std::string::npos);
  CHECK(text.str().find("no step's IK converged") != std::string::npos);
  CHECK(fs::exists(out));
}
