// hudor-calibrate on a synthetic capture folder with known ground truth
// (tests/retarget/synthetic_calibration_capture.hpp): the calibration file it writes holds the
// poses the capture was rendered with; an existing --out is refused and left as it was; a frame
// without the markers is refused, naming the frame, and nothing is written.

#include <filesystem>
#include <string>

#include <catch2/catch.hpp>

#include "app_test_support.hpp"
#include "hudor/core/app_main.hpp"
#include "hudor/retarget/calibration.hpp"
#include "synthetic_calibration_capture.hpp"

using namespace hudor;
namespace apps = hudor::test::apps;
namespace fs = std::filesystem;

TEST_CASE("hudor-calibrate writes the calibration from a capture folder, refuses to overwrite it and names a frame without markers",
          "[apps][calibrate]") {
  const fs::path scratch = apps::scratch_dir("calibrate");
  const test::SyntheticSetUp s = test::synthetic_capture(6);
  vision::write_calibration_capture(scratch / "capture", s.capture);
  const fs::path out = scratch / "calibration.json";
  const std::string command = apps::quoted(HUDOR_CALIBRATE_EXE) + " --capture " + apps::quoted(scratch / "capture") + " --out " + apps::quoted(out);
  apps::Run r = apps::run(command, scratch);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("H_RW (robot base -> world)") != std::string::npos);
  const retarget::Calibration c = retarget::load_calibration(out);
  REQUIRE(c.H_CW);
  // The tolerances of the chain's own test (tests/retarget/test_calibration_capture.cpp), set by
  // the detector's corner error.
  CHECK((c.H_CW->translation() - s.H_CW.translation()).norm() < 0.015);
  CHECK(test::angle_deg(c.H_CW->linear(), s.H_CW.linear()) < 1.5);
  CHECK((c.H_RW.translation() - s.H_RW.translation()).norm() < 0.015);
  CHECK(test::angle_deg(c.H_RW.linear(), s.H_RW.linear()) < 1.5);
  CHECK((c.H_OW.translation() - s.H_OW.translation()).norm() < 0.002);

  const std::string before = apps::read_text(out);
  r = apps::run(command, scratch);
  CHECK(r.exit_code == ExitStatus::error);
  CHECK(r.err.find(out.string() + " exists") != std::string::npos);
  CHECK(apps::read_text(out) == before);

  test::SyntheticSetUp blank = test::synthetic_capture(4);
  blank.capture.frames[2].setTo(cv::Scalar(170, 170, 170));
  vision::write_calibration_capture(scratch / "blank", blank.capture);
  const fs::path out2 = scratch / "blank_calibration.json";
  r = apps::run(apps::quoted(HUDOR_CALIBRATE_EXE) + " --capture " + apps::quoted(scratch / "blank") + " --out " + apps::quoted(out2), scratch);
  CHECK(r.exit_code == ExitStatus::error);
  CHECK(r.err.find((scratch / "blank" / "frames" / "000002.png").string() + ": the table marker (ArUco id 189) is not seen") != std::string::npos);
  CHECK_FALSE(fs::exists(out2));

  r = apps::run(apps::quoted(HUDOR_CALIBRATE_EXE) + " --out " + apps::quoted(out2), scratch);
  CHECK(r.exit_code == ExitStatus::usage);
  CHECK(r.err.find("--capture") != std::string::npos);
}

TEST_CASE("hudor-calibrate refuses --live with --capture, the options of --live without it, a bad --start, and without a ROS master leaves no --save folder",
          "[apps][calibrate]") {
  const fs::path scratch = apps::scratch_dir("calibrate_live");
  const std::string exe = apps::quoted(HUDOR_CALIBRATE_EXE);
  const std::string out = " --out " + apps::quoted(scratch / "calibration.json");
  apps::Run r = apps::run(exe + " --live --capture " + apps::quoted(scratch) + out, scratch);
  CHECK(r.exit_code == ExitStatus::usage);
  CHECK(r.err.find("give one of --capture DIR (a capture folder) and --live") != std::string::npos);
  r = apps::run(exe + " --capture " + apps::quoted(scratch) + " --poses 6" + out, scratch);
  CHECK(r.exit_code == ExitStatus::usage);
  CHECK(r.err.find("--poses is an option of --live") != std::string::npos);
  const std::string save = " --save " + apps::quoted(scratch / "capture");
#if HUDOR_CALIBRATE_WITH_ROS
  r = apps::run(exe + " --live" + save + out + " --start 0.1,nan,3", scratch);
  CHECK(r.exit_code == ExitStatus::usage);
  CHECK(r.err.find("--start '0.1,nan,3': 'nan' is not a finite number (rad)") != std::string::npos);
  r = apps::run(exe + " --live" + save + out + " --poses 2", scratch);
  CHECK(r.exit_code == ExitStatus::usage);
  CHECK(r.err.find("--poses") != std::string::npos);
  // A master nobody serves: the error names it, and neither --save nor --out is left behind.
  r = apps::run("ROS_MASTER_URI=http://127.0.0.1:9 " + exe + " --live" + save + out, scratch);
  CHECK(r.exit_code == ExitStatus::error);
  CHECK(r.err.find("no ROS master at http://127.0.0.1:9") != std::string::npos);
  CHECK_FALSE(fs::exists(scratch / "capture"));
  CHECK_FALSE(fs::exists(scratch / "calibration.json"));
  for (const auto& entry : fs::directory_iterator(scratch)) {  // no staging folder either
    const std::string name = entry.path().filename().string();
    CHECK((name == "stdout.txt" || name == "stderr.txt"));
  }
#else
  r = apps::run(exe + " --live" + save + out, scratch);
  CHECK(r.exit_code == ExitStatus::usage);
  CHECK(r.err.find("this build has no ROS bridge") != std::string::npos);
#endif
}
