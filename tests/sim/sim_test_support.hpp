#pragma once
// Shared set-up of the MuJoCo tests: the project's JACO + Allegro in the default scene with one
// red cube, generated files under the build tree.

#include <algorithm>
#include <filesystem>
#include <string>

#include <opencv2/core.hpp>

#include "hudor/robots/jaco_allegro.hpp"
#include "hudor/robots/hand_traits.hpp"
#include "hudor/sim/mujoco_env.hpp"
#include "hudor_test_support.hpp"

namespace hudor::test {

using JacoAllegro = hudor::robots::JacoAllegro;
using SimEnv = hudor::sim::MujocoEnvironment<JacoAllegro>;

// Fingertips 0.1 m above the table centre (index, middle, ring in a row 3 cm ahead of the thumb),
// from a damped least-squares IK on the model's tip positions. H_RW is the scene's base pose.
inline Configuration<JacoAllegro> hand_over_table(const Eigen::Isometry3d& H_RW) {
  Eigen::Matrix<double, 3, 4> targets_w;
  targets_w << 0.03, 0.03, 0.03, -0.03,  //
      0.045, 0.0, -0.045, 0.03,          //
      0.10, 0.10, 0.10, 0.10;
  const Eigen::Matrix<double, 3, 4> targets_r = H_RW.inverse() * targets_w;
  Configuration<JacoAllegro> q;
  q.head<6>() << 3.14, 4.0, 1.0, 4.2, 1.44, 1.32;  // an elbow-up start
  for (int i = 6; i < JacoAllegro::dof; ++i)
    q[i] = JacoAllegro::lower_limits[static_cast<std::size_t>(i)] +
           0.3 * (JacoAllegro::upper_limits[static_cast<std::size_t>(i)] - JacoAllegro::lower_limits[static_cast<std::size_t>(i)]);
  for (int it = 0; it < 300; ++it) {
    const Eigen::Matrix<double, 3, 4> error = targets_r - JacoAllegro::tip_positions(q);
    const auto jacobian = JacoAllegro::tip_jacobian(q);
    const Eigen::Matrix<double, 12, 12> jjt = jacobian * jacobian.transpose() + 1e-4 * Eigen::Matrix<double, 12, 12>::Identity();
    q += 0.5 * jacobian.transpose() * jjt.ldlt().solve(Eigen::Map<const Eigen::Matrix<double, 12, 1>>(error.data()));
    for (int i = 0; i < JacoAllegro::dof; ++i)
      q[i] = std::clamp(q[i], JacoAllegro::lower_limits[static_cast<std::size_t>(i)] + 0.05,
                        JacoAllegro::upper_limits[static_cast<std::size_t>(i)] - 0.05);
  }
  return q;
}

inline hudor::sim::SceneContent red_cube_scene() {
  hudor::sim::SceneContent c;
  c.asset_xml = "    <material name=\"red\" rgba=\"0.9 0.1 0.1 1\" specular=\"0\"/>\n";
  c.worldbody_xml =
      "    <body name=\"cube\" pos=\"0.1 -0.12 0.025\"><freejoint/>"
      "<geom type=\"box\" size=\"0.025 0.025 0.025\" material=\"red\" mass=\"0.1\" contype=\"1\" conaffinity=\"3\"/></body>\n";
  c.free_bodies = {"cube"};
  return c;
}

inline hudor::sim::MujocoEnvOptions sim_options(const std::string& name) {
  hudor::sim::MujocoEnvOptions o;
  o.scene.robot_urdf = source_dir() / "robots" / "jaco_allegro.urdf";
  o.scene.work_dir = binary_dir() / "test_scratch" / "sim" / name;
  return o;
}

// A view of an RgbImage as a cv::Mat (RGB order, no copy).
inline cv::Mat as_mat(const hudor::env::RgbImage& image) {
  return cv::Mat(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.data.data()));
}

}  // namespace hudor::test
