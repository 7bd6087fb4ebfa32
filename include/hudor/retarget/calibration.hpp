#pragma once
// Calibration between the three frames of a demonstration: the VR headset ("headset", O), the
// world (the table marker's frame, W) and the robot base (R), optionally the camera (C).
//
// Convention (the paper's): H_AB maps frame-A coordinates to frame-B coordinates, a_B = H_AB a_A.
// So H_RW maps robot-base coordinates to world coordinates (a_w = H_RW a_r), and a fingertip seen
// by the headset goes to the robot base by a_r = H_RW^-1 H_OW a_o.
//
// The world frame is the table marker's ArUco frame: origin at the marker centre, x to the
// marker's right, y up the marker, z out of the table (OpenCV's ArUco object frame).
// Lengths in metres, rotations as unit quaternions (w, x, y, z) in files.
//
// Eigen (and nlohmann-json for the file format) only: estimation from images is in
// hudor/vision/calibration_solver.hpp.

#include <cmath>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/SVD>

#include "hudor/retarget/io_detail.hpp"

namespace hudor::retarget {

template <class Scalar>
using Isometry3 = Eigen::Transform<Scalar, 3, Eigen::Isometry>;

/// Frame names as written in calibration files.
struct FrameNames {
  static constexpr const char* headset = "headset";
  static constexpr const char* world = "world";
  static constexpr const char* robot_base = "robot_base";
  static constexpr const char* camera = "camera";
};

/// The calibration in use for one demonstration or one robot set-up.
struct Calibration {
  Eigen::Isometry3d H_OW = Eigen::Isometry3d::Identity();  ///< headset -> world: a_w = H_OW a_o
  Eigen::Isometry3d H_RW = Eigen::Isometry3d::Identity();  ///< robot base -> world: a_w = H_RW a_r
  std::optional<Eigen::Isometry3d> H_CW;                   ///< camera -> world, when the camera was calibrated
};

/// H_OR = H_RW^-1 H_OW: headset coordinates to robot-base coordinates (a_r = H_OR a_o).
template <class Scalar>
[[nodiscard]] Isometry3<Scalar> headset_to_robot(const Isometry3<Scalar>& H_RW, const Isometry3<Scalar>& H_OW) {
  return H_RW.inverse(Eigen::Isometry) * H_OW;
}

/// Applies `H` to every 3-row block of `points_in` (rows 3f..3f+2 hold point f, one sample per
/// column, e.g. the 12 x N fingertip matrix) and writes `points_out`; no allocation.
template <class Scalar, class DerivedIn, class DerivedOut>
void transform_point_blocks(const Isometry3<Scalar>& H, const Eigen::MatrixBase<DerivedIn>& points_in,
                            const Eigen::MatrixBase<DerivedOut>& points_out_) {
  auto& points_out = const_cast<Eigen::MatrixBase<DerivedOut>&>(points_out_);
  eigen_assert(points_in.rows() % 3 == 0 && points_out.rows() == points_in.rows() && points_out.cols() == points_in.cols());
  for (Eigen::Index b = 0; b < points_in.rows(); b += 3)
    points_out.template middleRows<3>(b).noalias() =
        (H.linear() * points_in.template middleRows<3>(b)).colwise() + H.translation();
}

/// The chordal L2 mean of rotations (Markley et al. 2007): the unit quaternion maximising
/// sum (q_i . q)^2, the top eigenvector of sum q_i q_i^T; insensitive to the sign of each q_i.
template <class Scalar>
[[nodiscard]] Eigen::Quaternion<Scalar> average_rotation(std::span<const Eigen::Quaternion<Scalar>> rotations) {
  eigen_assert(!rotations.empty());
  Eigen::Matrix<Scalar, 4, 4> M = Eigen::Matrix<Scalar, 4, 4>::Zero();
  for (const auto& q : rotations) {
    const Eigen::Matrix<Scalar, 4, 1> v = q.normalized().coeffs();
    M.noalias() += v * v.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<Scalar, 4, 4>> eig(M);
  const Eigen::Matrix<Scalar, 4, 1> top = eig.eigenvectors().col(3);  // eigenvalues ascend
  Eigen::Quaternion<Scalar> mean(top(3), top(0), top(1), top(2));     // coeffs() order is x y z w
  if (mean.w() < Scalar(0)) mean.coeffs() = -mean.coeffs();
  return mean.normalized();
}

/// The mean of rigid poses: rotation by average_rotation, translation by the arithmetic mean.
template <class Scalar>
[[nodiscard]] Isometry3<Scalar> average_pose(std::span<const Isometry3<Scalar>> poses) {
  eigen_assert(!poses.empty());
  std::vector<Eigen::Quaternion<Scalar>> rotations;
  rotations.reserve(poses.size());
  Eigen::Matrix<Scalar, 3, 1> translation = Eigen::Matrix<Scalar, 3, 1>::Zero();
  for (const auto& H : poses) {
    rotations.emplace_back(H.rotation());
    translation += H.translation();
  }
  Isometry3<Scalar> mean = Isometry3<Scalar>::Identity();
  mean.linear() = average_rotation<Scalar>(rotations).toRotationMatrix();
  mean.translation() = translation / static_cast<Scalar>(poses.size());
  return mean;
}

/// H_OW from the table marker's pose as the headset sees it in several frames (H_WO_i: world,
/// i.e. table marker, -> headset). The poses are averaged, then inverted: the headset's noise is
/// on the marker's position in headset coordinates, which is what gets averaged.
template <class Scalar>
[[nodiscard]] Isometry3<Scalar> headset_to_world_from_table_marker(std::span<const Isometry3<Scalar>> H_WO_samples) {
  return average_pose<Scalar>(H_WO_samples).inverse(Eigen::Isometry);
}

/// A rigid transform fitted to point pairs, with its residuals.
template <class Scalar>
struct RigidFit {
  Isometry3<Scalar> transform = Isometry3<Scalar>::Identity();  ///< dst = transform * src
  Scalar rms_m = 0;                                              ///< root-mean-square point residual
  Scalar max_m = 0;                                              ///< largest point residual
};

/// Least-squares rigid transform with dst_i ~ R src_i + t (Kabsch / Umeyama without scale, by
/// SVD of the cross-covariance, reflection excluded). Throws RetargetError when the points are
/// fewer than 3 or collinear, since the rotation is then not determined.
template <class DerivedSrc, class DerivedDst>
[[nodiscard]] RigidFit<typename DerivedSrc::Scalar> fit_rigid_transform(const Eigen::MatrixBase<DerivedSrc>& src,
                                                                        const Eigen::MatrixBase<DerivedDst>& dst) {
  using Scalar = typename DerivedSrc::Scalar;
  using Vec3 = Eigen::Matrix<Scalar, 3, 1>;
  static_assert(DerivedSrc::RowsAtCompileTime == 3 && DerivedDst::RowsAtCompileTime == 3, "points are 3 x N");
  if (src.cols() != dst.cols())
    throw RetargetError("fit_rigid_transform: " + std::to_string(src.cols()) + " source points but " +
                        std::to_string(dst.cols()) + " destination points");
  if (src.cols() < 3) throw RetargetError("fit_rigid_transform: " + std::to_string(src.cols()) + " point pairs, need at least 3");
  const Vec3 src_mean = src.rowwise().mean();
  const Vec3 dst_mean = dst.rowwise().mean();
  const Eigen::Matrix<Scalar, 3, 3> cross = (dst.colwise() - dst_mean) * (src.colwise() - src_mean).transpose();
  Eigen::JacobiSVD<Eigen::Matrix<Scalar, 3, 3>> svd(cross, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Vec3 sigma = svd.singularValues();
  if (!(sigma(1) > Scalar(1e-9) * std::max(sigma(0), Scalar(1e-300))))
    throw RetargetError("fit_rigid_transform: the points are collinear or coincident (singular values " +
                        std::to_string(static_cast<double>(sigma(0))) + ", " + std::to_string(static_cast<double>(sigma(1))) +
                        ", " + std::to_string(static_cast<double>(sigma(2))) + "): the rotation is not determined");
  Eigen::Matrix<Scalar, 3, 3> D = Eigen::Matrix<Scalar, 3, 3>::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < Scalar(0)) D(2, 2) = Scalar(-1);
  RigidFit<Scalar> fit;
  fit.transform.linear() = svd.matrixU() * D * svd.matrixV().transpose();
  fit.transform.translation() = dst_mean - fit.transform.linear() * src_mean;
  Scalar sum_sq = 0;
  for (Eigen::Index i = 0; i < src.cols(); ++i) {
    const Scalar r = (fit.transform * Vec3(src.col(i)) - dst.col(i)).norm();
    sum_sq += r * r;
    fit.max_m = std::max(fit.max_m, r);
  }
  fit.rms_m = std::sqrt(sum_sq / static_cast<Scalar>(src.cols()));
  return fit;
}

/// The four corners of a square marker of side `length_m` in its own frame, in ArUco's order
/// (top-left, top-right, bottom-right, bottom-left; x right, y up, z out of the marker).
template <class Scalar = double>
[[nodiscard]] Eigen::Matrix<Scalar, 3, 4> marker_corners(Scalar length_m) {
  const Scalar h = length_m / Scalar(2);
  Eigen::Matrix<Scalar, 3, 4> c;
  c << -h, h, h, -h,  //
      h, h, -h, -h,   //
      0, 0, 0, 0;
  return c;
}

/// One arm pose of the robot-base calibration: the end effector from FK and the hand marker as
/// measured in the world (e.g. by the camera: H_MW = H_CW H_MC).
struct HandMarkerSample {
  Eigen::Isometry3d H_ER;  ///< end effector -> robot base, from forward kinematics
  Eigen::Isometry3d H_MW;  ///< hand marker -> world, measured
};

/// H_RW in least squares over many arm poses. Formulation: the hand marker's corners c_j are
/// known in the end-effector frame (`corners_eef_m`, ArUco corner order) and in the marker frame
/// (`marker_corners(marker_length_m)`); each pose i gives base points p_ij = H_ER_i c_j^E and
/// world points w_ij = H_MW_i c_j^M, and H_RW = argmin_H sum_ij |w_ij - H p_ij|^2 (closed form,
/// fit_rigid_transform). The residuals measure how well FK, the marker offset and the
/// measurements agree. Needs poses that are not all the same (at least 3 distinct corners).
[[nodiscard]] inline RigidFit<double> solve_robot_to_world(std::span<const HandMarkerSample> samples,
                                                           const Eigen::Matrix<double, 3, 4>& corners_eef_m,
                                                           double marker_length_m) {
  const Eigen::Matrix<double, 3, 4> corners_marker = marker_corners(marker_length_m);
  Eigen::Matrix3Xd base(3, 4 * static_cast<Eigen::Index>(samples.size()));
  Eigen::Matrix3Xd world(3, base.cols());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const auto col = static_cast<Eigen::Index>(4 * i);
    base.middleCols<4>(col) = samples[i].H_ER * corners_eef_m;
    world.middleCols<4>(col) = samples[i].H_MW * corners_marker;
  }
  return fit_rigid_transform(base, world);
}

namespace detail {

inline nlohmann::ordered_json pose_to_json(const Eigen::Isometry3d& H, const char* from, const char* to) {
  const Eigen::Quaterniond q(H.rotation());
  const Eigen::Vector3d t = H.translation();
  return {{"from", from}, {"to", to}, {"translation_m", {t.x(), t.y(), t.z()}}, {"rotation_wxyz", {q.w(), q.x(), q.y(), q.z()}}};
}

inline Eigen::Isometry3d pose_from_json(const JsonReader& reader, const nlohmann::json& transforms, const std::string& name,
                                        const char* from, const char* to) {
  const std::string path = "transforms." + name;
  const nlohmann::json& pose = reader.field(transforms, "transforms", name);
  reader.expect_string(pose, path, "from", from);
  reader.expect_string(pose, path, "to", to);
  const std::vector<double> t = reader.numbers(pose, path, "translation_m", 3);
  const std::vector<double> q = reader.numbers(pose, path, "rotation_wxyz", 4);
  const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  // Files written by hand carry a few digits: accept a small departure from unit norm, no more.
  if (std::abs(norm - 1.0) > 1e-4)
    fail(reader.file, "field '" + path + ".rotation_wxyz': not a unit quaternion (norm " + format_number(norm) + ")");
  Eigen::Isometry3d H = Eigen::Isometry3d::Identity();
  H.linear() = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  H.translation() = Eigen::Vector3d(t[0], t[1], t[2]);
  return H;
}

}  // namespace detail

/// The calibration as a JSON document (format "hudor-calibration", version 1).
[[nodiscard]] inline nlohmann::ordered_json calibration_to_json(const Calibration& calibration) {
  nlohmann::ordered_json transforms = {
      {"H_OW", detail::pose_to_json(calibration.H_OW, FrameNames::headset, FrameNames::world)},
      {"H_RW", detail::pose_to_json(calibration.H_RW, FrameNames::robot_base, FrameNames::world)}};
  if (calibration.H_CW) transforms["H_CW"] = detail::pose_to_json(*calibration.H_CW, FrameNames::camera, FrameNames::world);
  return {{"format", "hudor-calibration"},
          {"version", 1},
          {"convention", "H_AB maps frame-A coordinates to frame-B coordinates: a_B = H_AB a_A"},
          {"world_frame", "table marker (ArUco) frame: origin at its centre, x right, y up, z out of the table"},
          {"units", {{"length", "m"}, {"rotation", "unit quaternion w x y z"}}},
          {"transforms", transforms}};
}

/// Reads a calibration document; `file` names the source in messages.
[[nodiscard]] inline Calibration calibration_from_json(const nlohmann::json& root, const std::filesystem::path& file) {
  const detail::JsonReader reader{file};
  reader.expect_string(root, "", "format", "hudor-calibration");
  const int version = reader.integer(root, "", "version");
  if (version != 1) detail::fail(file, "field 'version': unsupported version " + std::to_string(version) + " (this reader knows 1)");
  const nlohmann::json& units = reader.field(root, "", "units");
  reader.expect_string(units, "units", "length", "m");
  reader.expect_string(units, "units", "rotation", "unit quaternion w x y z");
  const nlohmann::json& transforms = reader.field(root, "", "transforms");
  Calibration calibration;
  calibration.H_OW = detail::pose_from_json(reader, transforms, "H_OW", FrameNames::headset, FrameNames::world);
  calibration.H_RW = detail::pose_from_json(reader, transforms, "H_RW", FrameNames::robot_base, FrameNames::world);
  if (transforms.contains("H_CW"))
    calibration.H_CW = detail::pose_from_json(reader, transforms, "H_CW", FrameNames::camera, FrameNames::world);
  return calibration;
}

/// Writes `calibration` to `file` (JSON, frames and units named in the file).
inline void save_calibration(const std::filesystem::path& file, const Calibration& calibration) {
  detail::write_text_file(file, calibration_to_json(calibration).dump(2) + "\n");
}

/// Reads a calibration file; throws RetargetError naming the file, the field and the value.
[[nodiscard]] inline Calibration load_calibration(const std::filesystem::path& file) {
  return calibration_from_json(detail::read_json(file), file);
}

}  // namespace hudor::retarget
