// Calibration chain, rotation averaging, least-squares robot-base calibration and the JSON file.

#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "hudor/retarget/calibration.hpp"
#include "retarget_test_data.hpp"

using namespace hudor;
using hudor::test::make_pose;
using hudor::test::require_error_with;

namespace {

double rotation_angle_deg(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  return Eigen::AngleAxisd(A.transpose() * B).angle() * 180.0 / M_PI;
}

// A small random rotation of `sigma_rad` per axis.
Eigen::Matrix3d random_rotation(std::mt19937& rng, double sigma_rad) {
  std::normal_distribution<double> n(0.0, sigma_rad);
  const Eigen::Vector3d w(n(rng), n(rng), n(rng));
  return w.norm() > 0 ? Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix() : Eigen::Matrix3d::Identity();
}

}  // namespace

TEST_CASE("the calibration chain matches a hand-computed case", "[retarget][calibration]") {
  // H_OW: rotate 90 degrees about z, then move +1 m along x. H_RW: move +2 m along y.
  // a_o = (1, 0, 0) -> a_w = (0, 1, 0) + (1, 0, 0) = (1, 1, 0) -> a_r = a_w - (0, 2, 0) = (1, -1, 0).
  Eigen::Isometry3d H_OW = Eigen::Isometry3d::Identity();
  H_OW.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  H_OW.translation() = Eigen::Vector3d(1, 0, 0);
  Eigen::Isometry3d H_RW = Eigen::Isometry3d::Identity();
  H_RW.translation() = Eigen::Vector3d(0, 2, 0);
  const Eigen::Isometry3d H_OR = retarget::headset_to_robot<double>(H_RW, H_OW);
  CHECK((H_OR * Eigen::Vector3d(1, 0, 0) - Eigen::Vector3d(1, -1, 0)).norm() < 1e-15);

  // The same in float, through the allocation-free block transform on a 12 x 1 fingertip column.
  const retarget::Isometry3<float> H_ORf = retarget::headset_to_robot<float>(H_RW.cast<float>(), H_OW.cast<float>());
  Eigen::Matrix<float, 12, 1> a_o, a_r = Eigen::Matrix<float, 12, 1>::Zero();
  a_o << 1, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 1;
  retarget::transform_point_blocks(H_ORf, a_o, a_r);
  Eigen::Matrix<float, 12, 1> expected;
  // (0,0,0) -> (1,-2,0); (0,1,0) -> (-1,0,0)+(1,-2,0) = (0,-2,0); (0,0,1) -> (1,-2,1).
  expected << 1, -1, 0, 1, -2, 0, 0, -2, 0, 1, -2, 1;
  CHECK((a_r - expected).norm() < 1e-6f);
}

TEST_CASE("the mean of two rotations about one axis is the half-way rotation", "[retarget][calibration]") {
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 2, -0.5).normalized();
  const std::vector<Eigen::Quaterniond> q{Eigen::Quaterniond(Eigen::AngleAxisd(0.2, axis)),
                                          // the sign of a quaternion must not matter
                                          Eigen::Quaterniond(-Eigen::Quaterniond(Eigen::AngleAxisd(1.0, axis)).coeffs())};
  const Eigen::Quaterniond mean = retarget::average_rotation<double>(q);
  CHECK(mean.angularDistance(Eigen::Quaterniond(Eigen::AngleAxisd(0.6, axis))) < 1e-12);
}

TEST_CASE("H_OW from noisy headset views of the table marker is the inverse of their mean", "[retarget][calibration]") {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise_m(0.0, 0.002);
  const Eigen::Isometry3d H_WO_true = make_pose(0.3, -0.8, 2.0, 0.1, -0.4, 0.9);
  std::vector<Eigen::Isometry3d> samples;
  for (int i = 0; i < 16; ++i) {  // the reference code averages VR frames 5..20
    Eigen::Isometry3d H = H_WO_true;
    H.linear() = random_rotation(rng, 0.01) * H.linear();
    H.translation() += Eigen::Vector3d(noise_m(rng), noise_m(rng), noise_m(rng));
    samples.push_back(H);
  }
  const Eigen::Isometry3d H_OW = retarget::headset_to_world_from_table_marker<double>(samples);
  const Eigen::Isometry3d H_OW_true = H_WO_true.inverse();
  CHECK(rotation_angle_deg(H_OW.rotation(), H_OW_true.rotation()) < 0.5);
  // Expected error of the mean: per axis sqrt((0.01 rad * |t| ~ 1 m)^2 + (2 mm)^2) / sqrt(16) ~ 2.5 mm,
  // about 4.4 mm as a 3-D norm; the bound is 2.3 times that.
  CHECK((H_OW.translation() - H_OW_true.translation()).norm() < 0.01);
  // The noise-free case is exact.
  const std::vector<Eigen::Isometry3d> exact(5, H_WO_true);
  CHECK(retarget::headset_to_world_from_table_marker<double>(exact).isApprox(H_OW_true, 1e-12));
}

TEST_CASE("the rigid fit recovers a known transform and rejects collinear points", "[retarget][calibration]") {
  const Eigen::Isometry3d H = make_pose(1.0, -0.5, 2.5, 0.3, 0.2, -0.1);
  Eigen::Matrix3Xd src = Eigen::Matrix3Xd::Random(3, 10);
  const Eigen::Matrix3Xd dst = H * src;
  const auto fit = retarget::fit_rigid_transform(src, dst);
  CHECK(fit.transform.isApprox(H, 1e-12));
  CHECK(fit.rms_m < 1e-12);
  Eigen::Matrix3Xd line(3, 4);
  line << 0, 1, 2, 3, 0, 2, 4, 6, 0, 0, 0, 0;
  require_error_with([&] { (void)retarget::fit_rigid_transform(line, line); }, {"collinear"});
}

TEST_CASE("H_RW least squares recovers a known transform from noisy marker poses", "[retarget][calibration]") {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> noise_m(0.0, 0.002);
  const Eigen::Isometry3d H_RW_true = make_pose(0.02, -0.03, 1.5, 0.45, -0.2, 0.01);
  // The reference set-up's hand marker: corners at (0.034, +-0.025, -0.07 +- 0.025) in the EEF frame.
  Eigen::Matrix<double, 3, 4> corners_eef;
  corners_eef << 0.034, 0.034, 0.034, 0.034,  //
      -0.025, 0.025, 0.025, -0.025,           //
      -0.045, -0.045, -0.095, -0.095;
  // The marker frame in the EEF frame, consistent with those corners (marker_corners order).
  const Eigen::Matrix<double, 3, 4> corners_marker = retarget::marker_corners(0.05);
  const Eigen::Isometry3d H_ME = retarget::fit_rigid_transform(corners_marker, corners_eef).transform;
  REQUIRE((H_ME * corners_marker - corners_eef).norm() < 1e-12);

  std::vector<retarget::HandMarkerSample> samples;
  for (int i = 0; i < 50; ++i) {  // 50 arm poses, as the reference calibration
    const Eigen::Isometry3d H_ER = make_pose(u(rng), u(rng), u(rng), 0.3 + 0.2 * u(rng), 0.2 * u(rng), 0.3 + 0.2 * u(rng));
    Eigen::Isometry3d H_MW = H_RW_true * H_ER * H_ME;
    H_MW.linear() = random_rotation(rng, 0.5 * M_PI / 180) * H_MW.linear();
    H_MW.translation() += Eigen::Vector3d(noise_m(rng), noise_m(rng), noise_m(rng));
    samples.push_back({H_ER, H_MW});
  }
  const auto fit = retarget::solve_robot_to_world(samples, corners_eef, 0.05);
  // Expected: 2 mm per pose over a +-0.2 m spread of 50 poses ~ 0.14 degrees per axis (0.23 measured),
  // and that rotation error times the ~0.5 m lever to the poses in translation.
  CHECK(rotation_angle_deg(fit.transform.rotation(), H_RW_true.rotation()) < 0.5);
  CHECK((fit.transform.translation() - H_RW_true.translation()).norm() < 0.005);
  CHECK(fit.rms_m > 0.001);  // the residual reports the injected noise, not zero
  CHECK(fit.rms_m < 0.006);
}

TEST_CASE("a saved calibration loads back with the same transforms", "[retarget][calibration]") {
  retarget::Calibration c;
  c.H_OW = make_pose(0.1, 0.2, 0.3, 1, 2, 3);
  c.H_RW = make_pose(-1, 0.5, 2, -0.1, 0.0, 0.7);
  c.H_CW = make_pose(3, 0.2, 0.1, 0.2, 0.3, 1.1);
  const auto file = test::scratch_dir("calibration_round_trip") / "calibration.json";
  retarget::save_calibration(file, c);
  const auto loaded = retarget::load_calibration(file);
  CHECK(loaded.H_OW.isApprox(c.H_OW, 1e-14));
  CHECK(loaded.H_RW.isApprox(c.H_RW, 1e-14));
  REQUIRE(loaded.H_CW.has_value());
  CHECK(loaded.H_CW->isApprox(*c.H_CW, 1e-14));
  c.H_CW.reset();
  retarget::save_calibration(file, c);
  CHECK_FALSE(retarget::load_calibration(file).H_CW.has_value());
}

TEST_CASE("bad calibration files are rejected with the file, the field and the value", "[retarget][calibration][bad_input]") {
  const auto dir = test::scratch_dir("calibration_bad");
  const auto file = dir / "calibration.json";
  const auto good = [&] { retarget::save_calibration(file, retarget::Calibration{}); };

  good();
  test::edit_file(file, "\"from\": \"robot_base\"", "\"from\": \"camera\"");
  require_error_with([&] { (void)retarget::load_calibration(file); }, {"calibration.json", "transforms.H_RW.from", "\"camera\"", "\"robot_base\""});

  good();
  test::edit_file(file, "\"length\": \"m\"", "\"length\": \"mm\"");
  require_error_with([&] { (void)retarget::load_calibration(file); }, {"calibration.json", "units.length", "\"mm\""});

  good();
  test::edit_file(file, "1.0,\n        0.0,\n        0.0,\n        0.0", "0.5,\n        0.0,\n        0.0,\n        0.0");
  require_error_with([&] { (void)retarget::load_calibration(file); }, {"calibration.json", "rotation_wxyz", "not a unit quaternion", "0.5"});

  good();
  test::edit_file(file, "\"translation_m\"", "\"translation_mm\"");
  require_error_with([&] { (void)retarget::load_calibration(file); }, {"calibration.json", "missing field", "translation_m"});

  good();
  test::edit_file(file, "\"version\": 1", "\"version\": 7");
  require_error_with([&] { (void)retarget::load_calibration(file); }, {"calibration.json", "version", "7"});

  require_error_with([&] { (void)retarget::load_calibration(dir / "absent.json"); }, {"absent.json", "cannot open"});
}
