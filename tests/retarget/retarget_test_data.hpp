#pragma once
// Synthetic demonstrations and file helpers for the retarget tests.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string>
#include <utility>

#include <catch2/catch.hpp>

#include "hudor/retarget/demonstration.hpp"
#include "hudor_test_support.hpp"

namespace hudor::test {

// A fresh, empty folder below the build tree for one test.
inline std::filesystem::path scratch_dir(const std::string& name) {
  const std::filesystem::path dir = binary_dir() / "test_scratch" / "retarget" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void write_text(const std::filesystem::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::trunc);
  out << text;
}

// Replaces the first occurrence of `from` in `file` by `to`; fails the test if absent.
inline void edit_file(const std::filesystem::path& file, const std::string& from, const std::string& to) {
  std::string text = read_text(file);
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  text.replace(at, from.size(), to);
  write_text(file, text);
}

inline Eigen::Isometry3d make_pose(double rx, double ry, double rz, double tx, double ty, double tz) {
  Eigen::Isometry3d H = Eigen::Isometry3d::Identity();
  H.linear() = (Eigen::AngleAxisd(rz, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(ry, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rx, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  H.translation() = Eigen::Vector3d(tx, ty, tz);
  return H;
}

// A demonstration with a 60 Hz fingertip stream of `samples` samples starting at t0 and a 30 Hz
// camera; fingertips move on smooth curves so that interpolation has something to do.
inline retarget::Demonstration make_demonstration(int samples = 120, bool with_wrist = true, double t0 = 100.0) {
  retarget::Demonstration demo;
  demo.task = "card_sliding";
  auto& s = demo.fingertips;
  s.position_m.resize(12, samples);
  for (int k = 0; k < samples; ++k) {
    const double t = t0 + k / 60.0;
    s.time_s.push_back(t);
    for (int f = 0; f < 4; ++f)
      s.position_m.col(k).segment<3>(3 * f) =
          Eigen::Vector3d(0.1 * f + 0.05 * std::sin(t), 0.02 * f - 0.03 * std::cos(2 * t), 0.3 + 0.01 * t + 0.001 * f);
    if (with_wrist) s.wrist_pose.push_back(make_pose(0.1 * std::sin(t), 0.2, -0.3 + 0.01 * k, 0.1, 0.2 + 0.001 * k, 0.4));
  }
  for (int k = 0; k < 25; ++k) {  // the table marker seen by the headset before the demonstration
    demo.table_marker_in_headset.time_s.push_back(t0 - 1.0 + k / 60.0);
    demo.table_marker_in_headset.pose.push_back(make_pose(2.9, 0.1 + 0.001 * k, -0.2, 0.05, -0.4, 0.7 + 0.0001 * k));
  }
  demo.pinch = {t0 + 0.2, t0 + (samples - 10) / 60.0};
  for (int k = 0; t0 + 0.01 + k / 30.0 < s.time_s.back(); ++k) demo.frames.time_s.push_back(t0 + 0.01 + k / 30.0);
  demo.frames.source = retarget::FrameSource::video;
  demo.frames.path = "video.mp4";
  demo.intrinsics = {480, 480, 600.5, 601.25, 240.5, 239.75, {0.01, -0.02, 0.001, 0.0005, 0.003}};
  demo.calibration.H_OW = make_pose(0.1, -0.2, 0.3, 0.5, -0.25, 1.0);
  demo.calibration.H_RW = make_pose(-0.4, 0.05, 1.2, -0.3, 0.6, 0.1);
  demo.calibration.H_CW = make_pose(2.5, 0.1, -0.2, 0.0, 0.4, 0.8);
  return demo;
}

// Writes `demo` into `dir` with placeholder frame files so that the Eigen-only loader accepts it.
inline void write_with_placeholder_frames(const std::filesystem::path& dir, const retarget::Demonstration& demo) {
  retarget::write_demonstration(dir, demo);
  if (demo.frames.source == retarget::FrameSource::video) {
    write_text(dir / demo.frames.path, "placeholder");
  } else {
    std::filesystem::create_directories(dir / demo.frames.path);
    for (int k = 0; k < demo.frames.size(); ++k)
      write_text(dir / demo.frames.path / retarget::image_frame_name(k, demo.frames.image_extension), "placeholder");
  }
}

// Runs `fn`, requires an `Exception` whose message contains every one of `parts`.
template <class Exception, class Fn>
void require_error_with_type(Fn&& fn, std::initializer_list<std::string> parts) {
  try {
    fn();
  } catch (const Exception& e) {
    const std::string message = e.what();
    INFO("message: " << message);
    for (const auto& part : parts) CHECK(message.find(part) != std::string::npos);
    return;
  }
  FAIL("no exception of the expected type thrown");
}

// Runs `fn`, requires a RetargetError whose message contains every one of `parts`.
template <class Fn>
void require_error_with(Fn&& fn, std::initializer_list<std::string> parts) {
  require_error_with_type<retarget::RetargetError>(std::forward<Fn>(fn), parts);
}

}  // namespace hudor::test
