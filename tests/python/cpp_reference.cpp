// The C++ results the Python tests compare the bindings with: each command reads its inputs from
// .npy files in DIR, calls the library directly (no binding code in between) and writes .npy files.
//
//   hudor-test-python-reference fk ROBOT DIR           q (M, dof) -> tips (M, T, 3), jacobian (M, 3T, dof)
//   hudor-test-python-reference ik ROBOT SOLVER DIR    targets (M, T, 3), seeds (M, dof)[, table (4,)] -> q, status (M,) uint8, residual
//   hudor-test-python-reference motion DIR             positions (T, N, 2) float32, visible (T, N), options (2,) -> motion (T, 3) float32
//   hudor-test-python-reference rewards DIR            human (T, 3), robot (T, 3), options (2,) -> rewards
//   hudor-test-python-reference sinkhorn DIR           a, b, cost -> plan
//   hudor-test-python-reference point_ot DIR           human_positions, human_visible, robot_positions, robot_visible -> rewards
//   hudor-test-python-reference image_ot DIR           robot, human (features, float64) -> rewards
//   hudor-test-python-reference hog DIR                frames (T, H, W, 3) float32 -> features (T, d) float32
//   hudor-test-python-reference track DIR              frames (T, H, W, 3) uint8, queries (N, 2) float32 -> positions, visible
// ROBOT: JacoAllegro, AllegroHandRight, KinovaJ2n6s300, KinovaJ2n6s300Gripper; SOLVER: dls, gd, table
// (a half-space table: normal xyz and height in table.npy).

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "hudor/retarget/damped_least_squares_ik.hpp"
#include "hudor/retarget/gradient_descent_ik.hpp"
#include "hudor/retarget/table_clearance_ik.hpp"
#include "hudor/reward/features.hpp"
#include "hudor/reward/object_motion.hpp"
#include "hudor/reward/object_rewards.hpp"
#include "hudor/reward/ot_rewards.hpp"
#include "hudor/reward/sinkhorn.hpp"
#include "hudor/robots/hand_traits.hpp"
#include "hudor/tracking/npy.hpp"
#include "hudor/tracking/point_tracker.hpp"
#include "hudor/tracking/rigid_tracker.hpp"

namespace {

namespace fs = std::filesystem;
namespace npy = hudor::tracking::npy;
using RowMatrixd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct Input {
  npy::Array array;
  std::vector<double> values;  // every element as double, C order
  [[nodiscard]] std::int64_t dim(std::size_t i) const { return array.shape.at(i); }
};

Input read(const fs::path& dir, const std::string& name) {
  Input in{npy::read(dir / (name + ".npy")), {}};
  in.values.resize(static_cast<std::size_t>(in.array.size()));
  for (std::int64_t i = 0; i < in.array.size(); ++i) in.values[static_cast<std::size_t>(i)] = in.array.value(i);
  return in;
}

template <class T>
void write(const fs::path& dir, const std::string& name, npy::DType dtype, const std::vector<std::int64_t>& shape, const T* data) {
  npy::write(dir / (name + ".npy"), dtype, shape, data);
}

void write_doubles(const fs::path& dir, const std::string& name, const std::vector<std::int64_t>& shape, const std::vector<double>& v) {
  write(dir, name, npy::DType::float64, shape, v.data());
}

template <class Robot>
void fk(const fs::path& dir) {
  const Input q = read(dir, "q");
  const std::int64_t M = q.dim(0);
  constexpr int D = Robot::dof, T = Robot::num_tips;
  std::vector<double> tips, jacobian;
  for (std::int64_t m = 0; m < M; ++m) {
    const hudor::Configuration<Robot> qm = Eigen::Map<const hudor::Configuration<Robot>>(q.values.data() + m * D);
    const hudor::TipPositions<Robot> p = Robot::tip_positions(qm);
    const hudor::TipJacobian<Robot> j = Robot::tip_jacobian(qm);
    for (int t = 0; t < T; ++t)
      for (int a = 0; a < 3; ++a) tips.push_back(p(a, t));
    for (int r = 0; r < 3 * T; ++r)
      for (int c = 0; c < D; ++c) jacobian.push_back(j(r, c));
  }
  write_doubles(dir, "tips", {M, T, 3}, tips);
  write_doubles(dir, "jacobian", {M, 3 * T, D}, jacobian);
}

template <class Robot, class Solver>
void solve_all(const Solver& solver, const fs::path& dir) {
  const Input targets = read(dir, "targets"), seeds = read(dir, "seeds");
  constexpr int D = Robot::dof, T = Robot::num_tips;
  const std::int64_t M = targets.dim(0);
  std::vector<double> q, residual;
  std::vector<unsigned char> status;
  for (std::int64_t m = 0; m < M; ++m) {
    const hudor::TipPositions<Robot> tips = Eigen::Map<const hudor::TipPositions<Robot>>(targets.values.data() + m * 3 * T);
    const hudor::Configuration<Robot> seed = Eigen::Map<const hudor::Configuration<Robot>>(seeds.values.data() + m * D);
    const auto r = solver.solve(tips, seed);
    for (int j = 0; j < D; ++j) q.push_back(r.q[j]);
    residual.push_back(r.residual_m);
    status.push_back(static_cast<unsigned char>(r.status));
  }
  write_doubles(dir, "q", {M, D}, q);
  write_doubles(dir, "residual", {M}, residual);
  write(dir, "status", npy::DType::uint8, {M}, status.data());
}

template <class Robot>
void ik(const std::string& solver, const fs::path& dir) {
  namespace rt = hudor::retarget;
  if (solver == "dls") return solve_all<Robot>(rt::DampedLeastSquaresIk<Robot>(), dir);
  if (solver == "gd") return solve_all<Robot>(rt::GradientDescentIk<Robot>(), dir);
  if (solver == "table") {
    const Input t = read(dir, "table");
    const auto table = hudor::collision::Table::halfspace({t.values[0], t.values[1], t.values[2]}, t.values[3]);
    return solve_all<Robot>(rt::TableClearanceIk<Robot>(table), dir);
  }
  throw std::runtime_error("unknown solver " + solver);
}

hudor::tracking::PointTracksf tracks(const fs::path& dir, const std::string& prefix) {
  const Input p = read(dir, prefix + "positions"), v = read(dir, prefix + "visible");
  hudor::tracking::PointTracksf out(static_cast<int>(p.dim(0)), static_cast<int>(p.dim(1)));
  for (std::size_t i = 0; i < p.values.size(); ++i) out.positions.data()[i] = static_cast<float>(p.values[i]);
  for (std::size_t i = 0; i < v.values.size(); ++i) out.visible.data()[i] = v.values[i] != 0;
  return out;
}

void motion(const fs::path& dir) {
  const Input options = read(dir, "options");
  hudor::reward::MotionOptions o;
  o.points.use_occluded_estimates = options.values[0] != 0;
  o.points.min_visible_points = static_cast<int>(options.values[1]);
  const auto m = hudor::reward::object_motion(tracks(dir, ""), o);
  write(dir, "motion", npy::DType::float32, {m.cols(), 3}, m.data());
}

void rewards(const fs::path& dir) {
  const Input h = read(dir, "human"), r = read(dir, "robot"), options = read(dir, "options");
  hudor::reward::RewardOptions o;
  o.rotation = options.values[0] != 0;
  o.last_frames = static_cast<int>(options.values[1]);
  const Eigen::Map<const Eigen::Matrix3Xd> hm(h.values.data(), 3, h.dim(0)), rm(r.values.data(), 3, r.dim(0));
  const Eigen::VectorXd out = hudor::reward::object_rewards(hm, rm, o);
  write(dir, "rewards", npy::DType::float64, {out.size()}, out.data());
}

void sinkhorn(const fs::path& dir) {
  const Input a = read(dir, "a"), b = read(dir, "b"), c = read(dir, "cost");
  const Eigen::Map<const Eigen::VectorXd> va(a.values.data(), a.dim(0)), vb(b.values.data(), b.dim(0));
  const Eigen::Map<const RowMatrixd> mc(c.values.data(), c.dim(0), c.dim(1));
  const RowMatrixd plan = hudor::reward::sinkhorn(va, vb, mc);
  write(dir, "plan", npy::DType::float64, {plan.rows(), plan.cols()}, plan.data());
}

void point_ot(const fs::path& dir) {
  const Eigen::VectorXf out = hudor::reward::point_ot_rewards(tracks(dir, "human_"), tracks(dir, "robot_"));
  write(dir, "rewards", npy::DType::float32, {out.size()}, out.data());
}

void image_ot(const fs::path& dir) {
  const Input r = read(dir, "robot"), h = read(dir, "human");
  const Eigen::Map<const RowMatrixd> mr(r.values.data(), r.dim(0), r.dim(1)), mh(h.values.data(), h.dim(0), h.dim(1));
  const Eigen::VectorXd out = hudor::reward::image_ot_rewards(mr, mh);
  write(dir, "rewards", npy::DType::float64, {out.size()}, out.data());
}

void hog(const fs::path& dir) {
  const Input f = read(dir, "frames");
  std::vector<hudor::reward::Image> images;
  const std::int64_t T = f.dim(0), H = f.dim(1), W = f.dim(2);
  for (std::int64_t t = 0; t < T; ++t) {
    hudor::reward::Image image;
    image.channels = 3;
    image.pixels.resize(H, W * 3);
    for (std::int64_t i = 0; i < H * W * 3; ++i) image.pixels.data()[i] = static_cast<float>(f.values[static_cast<std::size_t>(t * H * W * 3 + i)]);
    images.push_back(image);
  }
  const Eigen::MatrixXf features = hudor::reward::encode_frames(hudor::reward::HogEncoder{}, images);
  const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows = features;
  write(dir, "features", npy::DType::float32, {rows.rows(), rows.cols()}, rows.data());
}

void track(const fs::path& dir) {
  const npy::Array f = npy::read(dir / "frames.npy");
  const Input q = read(dir, "queries");
  std::vector<cv::Mat> frames;
  const auto H = static_cast<int>(f.shape[1]), W = static_cast<int>(f.shape[2]);
  for (std::int64_t t = 0; t < f.shape[0]; ++t)
    frames.emplace_back(H, W, CV_8UC3, const_cast<unsigned char*>(f.data.data() + t * H * W * 3));
  Eigen::Matrix2Xf queries(2, q.dim(0));
  for (std::int64_t n = 0; n < q.dim(0); ++n) queries.col(n) << static_cast<float>(q.values[2 * n]), static_cast<float>(q.values[2 * n + 1]);
  hudor::tracking::RigidObjectTracker tracker;
  const auto out = hudor::tracking::track_frames(tracker, std::span<const cv::Mat>(frames), queries);
  write(dir, "positions", npy::DType::float32, {out.num_frames(), out.num_points(), 2}, out.positions.data());
  write(dir, "visible", npy::DType::boolean, {out.num_frames(), out.num_points()}, out.visible.data());
}

template <class F>
void with_robot(const std::string& name, F&& f) {
  namespace r = hudor::robots;
  if (name == "JacoAllegro") return f(r::JacoAllegro{});
  if (name == "AllegroHandRight") return f(r::AllegroHandRight{});
  if (name == "KinovaJ2n6s300") return f(r::KinovaJ2n6s300{});
  if (name == "KinovaJ2n6s300Gripper") return f(r::KinovaJ2n6s300Gripper{});
  throw std::runtime_error("unknown robot " + name);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::vector<std::string> a(argv + 1, argv + argc);
    if (a.size() == 3 && a[0] == "fk") {
      with_robot(a[1], [&](auto robot) { fk<decltype(robot)>(a[2]); });
    } else if (a.size() == 4 && a[0] == "ik") {
      with_robot(a[1], [&](auto robot) { ik<decltype(robot)>(a[2], a[3]); });
    } else if (a.size() == 2 && a[0] == "motion") {
      motion(a[1]);
    } else if (a.size() == 2 && a[0] == "rewards") {
      rewards(a[1]);
    } else if (a.size() == 2 && a[0] == "sinkhorn") {
      sinkhorn(a[1]);
    } else if (a.size() == 2 && a[0] == "point_ot") {
      point_ot(a[1]);
    } else if (a.size() == 2 && a[0] == "image_ot") {
      image_ot(a[1]);
    } else if (a.size() == 2 && a[0] == "hog") {
      hog(a[1]);
    } else if (a.size() == 2 && a[0] == "track") {
      track(a[1]);
    } else {
      std::cerr << "usage: hudor-test-python-reference (fk ROBOT | ik ROBOT SOLVER | motion | rewards | sinkhorn | point_ot | image_ot | hog | track) DIR\n";
      return 2;
    }
  } catch (const std::exception& e) {
    std::cerr << "hudor-test-python-reference: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
