#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/aruco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "hudor/bc/point_cloud.hpp"
#include "hudor/env/safety.hpp"
#include "sim_test_support.hpp"

using hudor::test::JacoAllegro;
using hudor::test::SimEnv;
using Q = hudor::Configuration<JacoAllegro>;

static_assert(hudor::env::Environment<SimEnv>);
static_assert(hudor::env::Environment<hudor::env::SafetyLayer<SimEnv>>);

namespace {

// The stated tracking tolerances of the position actuators (gravity-compensated PD, gains from
// the effort limits): holding a configuration, and following a trajectory within the velocity limits.
constexpr double k_hold_tolerance_rad = 1e-3;
// With the Allegro's joints capped near the real hand's 0.7 N m (ActuatorGains::effort_caps), a
// fast finger move saturates its actuator: 0.026 rad was measured at 60 % of the velocity limits.
constexpr double k_tracking_tolerance_rad = 0.03;

void write_png(const hudor::env::RgbImage& image, const std::string& name) {
  cv::Mat bgr;
  cv::cvtColor(hudor::test::as_mat(image), bgr, cv::COLOR_RGB2BGR);
  cv::imwrite((hudor::test::binary_dir() / "test_scratch" / "sim" / name).string(), bgr);
}

Eigen::Vector2d project(const hudor::env::CameraInfo& cam, const Eigen::Vector3d& p_w) {
  const Eigen::Vector3d p_c = cam.H_CW.inverse() * p_w;
  return cam.intrinsics.project(p_c);
}

}  // namespace

TEST_CASE("the scene compiles from the URDF with one actuator per robot joint", "[sim]") {
  SimEnv env(hudor::test::sim_options("compiles"), hudor::test::red_cube_scene());
  const mjModel* m = env.scene().model();
  CHECK(m->nu == JacoAllegro::dof);
  CHECK(env.scene().num_actuated() == JacoAllegro::dof);
  for (const auto name : JacoAllegro::joint_names) CHECK(mj_name2id(m, mjOBJ_JOINT, std::string(name).c_str()) >= 0);
  for (const auto name : JacoAllegro::tip_names) CHECK(mj_name2id(m, mjOBJ_BODY, std::string(name).c_str()) >= 0);
  CHECK(mj_name2id(m, mjOBJ_CAMERA, "rgb") >= 0);
  CHECK(mj_name2id(m, mjOBJ_GEOM, "table") >= 0);
  CHECK(std::filesystem::exists(hudor::test::binary_dir() / "test_scratch" / "sim" / "compiles" / "scene.xml"));
}

TEST_CASE("a missing robot joint is reported by name", "[sim]") {
  auto options = hudor::test::sim_options("bad_urdf");
  options.scene.robot_urdf = hudor::test::source_dir() / "robots" / "no_such_robot.urdf";
  CHECK_THROWS_WITH(SimEnv(options, hudor::test::red_cube_scene()), Catch::Contains("no_such_robot.urdf"));
}

TEST_CASE("MuJoCo's fingertips agree with the model's FK to 10 micrometres", "[sim]") {
  SimEnv env(hudor::test::sim_options("fk"), hudor::test::red_cube_scene());
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    Q q;
    for (int i = 0; i < JacoAllegro::dof; ++i) {
      const double lo = std::max(JacoAllegro::lower_limits[static_cast<std::size_t>(i)], -M_PI);
      const double hi = std::min(JacoAllegro::upper_limits[static_cast<std::size_t>(i)], M_PI);
      q[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
    }
    env.scene().set_joint_positions(q);
    env.scene().forward();
    const auto fk_w = env.robot_base_pose() * JacoAllegro::tip_positions(q);
    CHECK((fk_w - env.simulated_tip_positions_world()).cwiseAbs().maxCoeff() < 1e-5);
  }
}

TEST_CASE("the robot holds a configuration within 1 mrad", "[sim]") {
  SimEnv env(hudor::test::sim_options("hold"), hudor::test::red_cube_scene());
  const Q q_home = hudor::test::hand_over_table(env.robot_base_pose());
  env.reset({q_home, {}});
  for (int k = 0; k < 5; ++k) env.send_joint_targets(q_home);
  CHECK((env.observe().q - q_home).cwiseAbs().maxCoeff() < k_hold_tolerance_rad);
  // The IK's fingertips 0.1 m above the table, in MuJoCo's own kinematics.
  CHECK((env.simulated_tip_positions_world().row(2).array() - 0.1).abs().maxCoeff() < 5e-3);
}

TEST_CASE("the robot tracks a joint trajectory at 60 percent of the velocity limits within 0.03 rad", "[sim]") {
  auto options = hudor::test::sim_options("track");
  options.control_period_s = 0.05;
  SimEnv env(options, hudor::test::red_cube_scene());
  const Q q_home = hudor::test::hand_over_table(env.robot_base_pose());
  env.reset({q_home, {}});
  // q_i(t) = q_home_i + a_i (1 - cos w t): peak speed a_i w = 0.6 v_max_i, bounded inside the hand's limits.
  const double w = 2.0 * M_PI / 1.5;
  Q amplitude;
  for (int i = 0; i < JacoAllegro::dof; ++i)
    amplitude[i] = std::min(0.6 * JacoAllegro::velocity_limits[static_cast<std::size_t>(i)] / w, 0.1);
  double worst = 0.0;
  Q target = q_home;
  for (int k = 1; k <= 30; ++k) {
    const double t = k * env.control_period_s();
    target = q_home + amplitude * (1.0 - std::cos(w * t));
    env.send_joint_targets(target);
    worst = std::max(worst, (env.observe().q - target).cwiseAbs().maxCoeff());
  }
  INFO("worst tracking error " << worst << " rad");
  CHECK(worst < k_tracking_tolerance_rad);
  for (int k = 0; k < 10; ++k) env.send_joint_targets(target);
  CHECK((env.observe().q - target).cwiseAbs().maxCoeff() < k_hold_tolerance_rad);
}

TEST_CASE("a rendered frame shows the object under the colour mask where the camera model projects it", "[sim][render]") {
  SimEnv env(hudor::test::sim_options("mask"), hudor::test::red_cube_scene());
  env.reset({hudor::test::hand_over_table(env.robot_base_pose()), {}});
  const auto& frame = env.camera_frame();
  REQUIRE(frame.image.width == 480);
  REQUIRE(frame.image.height == 480);
  write_png(frame.image, "mask_frame.png");
  cv::Mat mask;
  cv::inRange(hudor::test::as_mat(frame.image), cv::Scalar(120, 0, 0), cv::Scalar(255, 60, 60), mask);
  const cv::Rect box = cv::boundingRect(mask);
  REQUIRE(cv::countNonZero(mask) > 200);
  // The cube's corners, projected with the reported intrinsics and H_CW, bound the mask.
  const Eigen::Vector3d centre = env.scene().body_pose("cube").translation();
  double u_min = 1e9, u_max = -1e9, v_min = 1e9, v_max = -1e9;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d corner = centre + 0.025 * Eigen::Vector3d(c & 1 ? 1 : -1, c & 2 ? 1 : -1, c & 4 ? 1 : -1);
    const Eigen::Vector2d uv = project(env.camera(), corner);
    u_min = std::min(u_min, uv.x());
    u_max = std::max(u_max, uv.x());
    v_min = std::min(v_min, uv.y());
    v_max = std::max(v_max, uv.y());
  }
  CHECK(box.x >= u_min - 2.0);
  CHECK(box.x + box.width - 1 <= u_max + 2.0);
  CHECK(box.y >= v_min - 2.0);
  CHECK(box.y + box.height - 1 <= v_max + 2.0);
  CHECK(box.width >= 0.8 * (u_max - u_min));
  CHECK(box.height >= 0.8 * (v_max - v_min));
}

TEST_CASE("rendered depth is MuJoCo's ray distance along the optical axis, and back-projects onto the cube", "[sim][render]") {
  hudor::sim::MujocoEnvOptions options = hudor::test::sim_options("depth");
  options.render_depth = true;
  SimEnv env(options, hudor::test::red_cube_scene());
  env.reset({hudor::test::hand_over_table(env.robot_base_pose()), {}});
  const auto& frame = env.camera_frame();
  const std::vector<float>& depth = env.camera_depth_m();
  const int w = frame.image.width, h = frame.image.height;
  REQUIRE(depth.size() == static_cast<std::size_t>(w) * h);
  // The reference: mj_ray from the camera's centre through each pixel of a grid, the distance
  // times the ray's cosine with the optical axis.
  const hudor::env::CameraInfo camera = env.camera();
  const hudor::CameraIntrinsics& k = camera.intrinsics;
  const Eigen::Vector3d origin = camera.H_CW.translation();
  int compared = 0, agree = 0;
  for (int v = 5; v < h; v += 20)
    for (int u = 5; u < w; u += 20) {
      const Eigen::Vector3d ray_c((u - k.cx_px) / k.fx_px, (v - k.cy_px) / k.fy_px, 1.0);
      const Eigen::Vector3d dir = camera.H_CW.linear() * ray_c.normalized();
      int geom = -1;
      const mjtNum distance = mj_ray(env.scene().model(), env.scene().data(), origin.data(), dir.data(), nullptr, 1, -1, &geom);
      const float rendered = depth[static_cast<std::size_t>(v) * w + u];
      if (geom < 0) continue;  // nothing along the ray
      ++compared;
      agree += std::abs(rendered - distance / ray_c.norm()) < 2e-3;
    }
  INFO(agree << " of " << compared << " pixels within 2 mm of the ray's depth");
  REQUIRE(compared > 400);
  CHECK(agree >= 0.97 * compared);  // the rest: a pixel's edge (the ray through its centre, the raster's coverage)
  // The red pixels back-project onto the cube's surface (a box of 2.5 cm half-sides).
  hudor::bc::DepthImage image = Eigen::Map<const hudor::bc::DepthImage>(depth.data(), h, w);
  const Eigen::Vector3d centre = env.scene().body_pose("cube").translation();
  cv::Mat mask;
  cv::inRange(hudor::test::as_mat(frame.image), cv::Scalar(120, 0, 0), cv::Scalar(255, 60, 60), mask);
  int red = 0, on_cube = 0;
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      if (mask.at<std::uint8_t>(v, u) == 0) continue;
      ++red;
      const Eigen::Vector3d p = camera.H_CW * (image(v, u) * Eigen::Vector3d((u - k.cx_px) / k.fx_px, (v - k.cy_px) / k.fy_px, 1.0));
      on_cube += ((p - centre).cwiseAbs().array() <= 0.025 + 2e-3).all() && ((p - centre).cwiseAbs().maxCoeff() >= 0.025 - 2e-3);
    }
  REQUIRE(red > 200);
  CHECK(on_cube >= 0.97 * red);
  hudor::bc::PointCloudSampler sampler;
  sampler.back_project(image, k, camera.H_CW);
  CHECK(sampler.cloud().cols() > 0.9 * w * h);
}

TEST_CASE("the ArUco marker is detected in a rendered frame at its pose in the scene", "[sim][render]") {
  SimEnv env(hudor::test::sim_options("aruco"), hudor::test::red_cube_scene());
  const auto& frame = env.camera_frame();
  cv::Mat grey;
  cv::cvtColor(hudor::test::as_mat(frame.image), grey, cv::COLOR_RGB2GRAY);
  std::vector<int> ids;
  std::vector<std::vector<cv::Point2f>> corners;
  const cv::Ptr<cv::aruco::DetectorParameters> parameters = cv::aruco::DetectorParameters::create();
  parameters->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  cv::aruco::detectMarkers(grey, cv::aruco::getPredefinedDictionary(cv::aruco::DICT_6X6_250), corners, ids, parameters);
  REQUIRE(ids.size() == 1);
  CHECK(ids[0] == 189);
  // Each detected corner lies on the projection of one of the marker's true corners.
  const Eigen::Isometry3d H_MW = env.scene().marker_pose();
  for (const cv::Point2f& detected : corners[0]) {
    double nearest_px = 1e9;
    for (int c = 0; c < 4; ++c) {
      const Eigen::Vector3d corner_w = H_MW * Eigen::Vector3d(c & 1 ? 0.025 : -0.025, c & 2 ? 0.025 : -0.025, 0.0);
      nearest_px = std::min(nearest_px, (project(env.camera(), corner_w) - Eigen::Vector2d(detected.x, detected.y)).norm());
    }
    CHECK(nearest_px < 1.5);
  }
  const auto& k = env.camera().intrinsics;
  const cv::Matx33d camera_matrix(k.fx_px, 0, k.cx_px, 0, k.fy_px, k.cy_px, 0, 0, 1);
  std::vector<cv::Vec3d> rvecs, tvecs;
  cv::aruco::estimatePoseSingleMarkers(corners, 0.05, camera_matrix, cv::Mat(), rvecs, tvecs);
  // The marker's centre and normal, in the camera frame, from the scene.
  const Eigen::Isometry3d H_WC = env.camera().H_CW.inverse();
  const Eigen::Vector3d centre_c = H_WC * env.scene().marker_pose().translation();
  const Eigen::Vector3d normal_c = H_WC.linear() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d t(tvecs[0][0], tvecs[0][1], tvecs[0][2]);
  cv::Matx33d r;
  cv::Rodrigues(rvecs[0], r);
  const Eigen::Vector3d z(r(0, 2), r(1, 2), r(2, 2));
  INFO("detected " << t.transpose() << " expected " << centre_c.transpose());
  // A 5 cm marker at 0.85 m spans about 45 px: half a pixel of corner error is 1 percent of depth.
  CHECK((t - centre_c).norm() < 0.02 * centre_c.norm());
  CHECK(std::acos(std::clamp(z.dot(normal_c), -1.0, 1.0)) < 5.0 * M_PI / 180.0);
}

TEST_CASE("frames come at the camera's rate and are stamped on the environment clock", "[sim][render]") {
  auto options = hudor::test::sim_options("frame_rate");
  options.control_period_s = 0.05;
  SimEnv env(options, hudor::test::red_cube_scene());
  const Q q_home = hudor::test::hand_over_table(env.robot_base_pose());
  env.reset({q_home, {}});
  CHECK(env.camera_frame().stamp_s == 0.0);
  env.send_joint_targets(q_home);  // t = 0.05: the last frame instant is 1/30 s
  CHECK(env.camera_frame().stamp_s == Approx(1.0 / 30.0).margin(0.0021));
  env.send_joint_targets(q_home);  // t = 0.10 = 3/30 s
  CHECK(env.camera_frame().stamp_s == Approx(0.1).margin(0.0021));
  CHECK(env.camera_frame().stamp_s <= env.time_s());
}

TEST_CASE("the robot is driven through the safety layer in the scene", "[sim][safety]") {
  SimEnv env(hudor::test::sim_options("safety"), hudor::test::red_cube_scene());
  const Q q_home = hudor::test::hand_over_table(env.robot_base_pose());
  env.reset({q_home, {}});
  auto limits = hudor::env::SafetyLimits<JacoAllegro>::from_model(env.control_period_s());
  limits.workspace_min_m = env.robot_base_pose().inverse() * Eigen::Vector3d(-0.5, -0.5, 0.01);  // base yaw 0: a box
  limits.workspace_max_m = env.robot_base_pose().inverse() * Eigen::Vector3d(0.5, 0.5, 0.8);
  limits.max_observation_age_s = 1e-6;
  hudor::env::SafetyLayer safe(env, limits);
  Q step = q_home;
  step[1] += 0.5 * JacoAllegro::velocity_limits[1] * env.control_period_s();
  CHECK(safe.send_joint_targets(step).outcome == hudor::env::SafetyReport<JacoAllegro>::Outcome::forwarded);
  Q down = step;
  down[1] -= 0.9 * JacoAllegro::velocity_limits[1] * env.control_period_s();
  for (int k = 0; k < 3; ++k) safe.send_joint_targets(down);
  Q bad = step;
  bad[7] = std::numeric_limits<double>::quiet_NaN();
  const auto& report = safe.send_joint_targets(bad);
  CHECK(report.refused());
  CHECK(report.has(hudor::env::SafetyCheck::non_finite));
  CHECK((env.observe().q - safe.hold_target()).cwiseAbs().maxCoeff() < k_tracking_tolerance_rad);
}

TEST_CASE("a state rendered before gives its image and depth again, after render_now of another state too", "[sim][render]") {
  hudor::sim::MujocoEnvOptions options = hudor::test::sim_options("rendered_again");
  options.render_depth = true;
  SimEnv env(options, hudor::test::red_cube_scene());
  const Q q_a = hudor::test::hand_over_table(env.robot_base_pose());
  Q q_b = q_a;
  q_b(0) += 0.4;  // the arm swung about its base: another image and depth
  env.reset({q_a, {}});
  const std::vector<std::uint8_t> image_a = env.camera_frame().image.data;
  const std::vector<float> depth_a = env.camera_depth_m();
  env.reset({q_b, {}});
  hudor::env::RgbImage now;
  env.render_now(now);  // state b into the renderer's depth buffer
  CHECK(now.data != image_a);
  env.reset({q_a, {}});  // state a again: the same image, and a's depth, not b's
  CHECK(env.camera_frame().image.data == image_a);
  CHECK(env.camera_depth_m() == depth_a);
  env.reset({q_a, {}});  // and once more without anything in between
  CHECK(env.camera_frame().image.data == image_a);
  CHECK(env.camera_depth_m() == depth_a);
  env.render_now(now);  // a fresh render of the same state: the image served
  CHECK(now.data == image_a);
}

// hudor-train --envs N makes and renders N scenes on N threads. MuJoCo's XML compiler mixed two
// scenes compiled at once (scene.hpp) and OSMesa crashed in about 1 of 30 training runs with two
// threads rendering (offscreen_renderer.hpp); both now take a lock. Here two environments are made
// at once and render at once, and each thread's frames are the ones a lone environment renders.
// (Without the compiler's lock this failed 4 of 27 times; the render crash needs a longer run than
// this test's: without the render lock it passed 30 of 30.)
TEST_CASE("environments rendering on two threads at once each render the frames of an environment alone", "[sim][render]") {
  constexpr int k_renders = 40;
  std::vector<Q> states;
  std::vector<std::vector<std::uint8_t>> alone;
  {
    SimEnv env(hudor::test::sim_options("threads_alone"), hudor::test::red_cube_scene());
    const Q q = hudor::test::hand_over_table(env.robot_base_pose());
    for (int k = 0; k < 3; ++k) {
      Q s = q;
      s(0) += 0.2 * k;  // the arm swung about its base
      states.push_back(s);
      env.reset({s, {}});
      hudor::env::RgbImage image;
      env.render_now(image);
      alone.push_back(image.data);
    }
  }
  REQUIRE(alone[0] != alone[1]);
  std::array<int, 2> same{0, 0};
  std::array<std::string, 2> failure;
  std::vector<std::thread> threads;
  for (int t = 0; t < 2; ++t)
    threads.emplace_back([&, t] {
      try {
        SimEnv env(hudor::test::sim_options("threads_" + std::to_string(t)), hudor::test::red_cube_scene());  // made on its thread
        hudor::env::RgbImage image;
        for (int k = 0; k < k_renders; ++k) {
          const std::size_t s = static_cast<std::size_t>(k + t) % states.size();
          env.reset({states[s], {}});
          env.render_now(image);
          if (image.data == alone[s]) ++same[static_cast<std::size_t>(t)];
        }
      } catch (const std::exception& e) {
        failure[static_cast<std::size_t>(t)] = e.what();
      }
    });
  for (std::thread& t : threads) t.join();
  CHECK(failure[0] == "");
  CHECK(failure[1] == "");
  CHECK(same[0] == k_renders);
  CHECK(same[1] == k_renders);
}
