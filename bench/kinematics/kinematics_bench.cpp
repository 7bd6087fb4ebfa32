// Generated JACO+Allegro kinematics (hudor) against orocos-kdl on the same URDF, same binary:
// BM_<Operation>/hudor, BM_<Operation>/kdl (per-tip chain solvers) and BM_<Operation>/kdl_tree
// (tree solvers). Each iteration takes the next of 1024 pre-drawn random configurations.
//   hudor-bench-kinematics --benchmark_format=json
// With -DHUDOR_BENCH_KINEMATICS_BASELINE=<dir> (headers of an earlier hudor-codegen in namespace
// hudor::baseline, made by bench/kinematics/baseline_headers.sh), BM_<Operation>/hudor_baseline runs
// the same loops on them, so a change to the generator is measured side by side in one run.
#include <array>
#include <cmath>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include <hudor/kinematics/configuration.hpp>
#include <hudor/kinematics/sincos.hpp>
#include <hudor/robots/jaco_allegro.hpp>
#include <hudor/robots/kinova_j2n6s300.hpp>

#ifdef HUDOR_BENCH_BASELINE
#include <jaco_allegro.hpp>
#include <kinova_j2n6s300.hpp>
#endif

#ifdef HUDOR_BENCH_WITH_KDL
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/tree.hpp>
#include <kdl/treefksolverpos_recursive.hpp>
#include <kdl/treejnttojacsolver.hpp>
#include <kdl_parser/kdl_parser.hpp>
#endif

namespace {

using Robot = hudor::robots::JacoAllegro;
using Arm = hudor::robots::KinovaJ2n6s300;
constexpr std::size_t k_configurations = 1024;

template <class R = Robot>
const std::vector<hudor::Configuration<R>>& configurations() {
  static const std::vector<hudor::Configuration<R>> qs = [] {
    hudor::SplitMix64 rng(7);
    std::vector<hudor::Configuration<R>> v;
    for (std::size_t i = 0; i < k_configurations; ++i) v.push_back(hudor::random_configuration<R>(rng));
    return v;
  }();
  return qs;
}

template <class R>
void BM_TipPositions(benchmark::State& state) {
  const auto& qs = configurations<R>();
  hudor::TipPositions<R> p;
  std::size_t i = 0;
  for (auto _ : state) {
    R::tip_positions(qs[i++ % k_configurations], p);
    benchmark::DoNotOptimize(p.data());
    benchmark::ClobberMemory();
  }
}

template <class R>
void BM_LinkPoses(benchmark::State& state) {
  const auto& qs = configurations<R>();
  std::array<Eigen::Isometry3d, R::num_links> poses;
  std::size_t i = 0;
  for (auto _ : state) {
    R::link_poses(qs[i++ % k_configurations], poses);
    benchmark::DoNotOptimize(poses.data());
    benchmark::ClobberMemory();
  }
}

template <class R>
void BM_TipJacobian(benchmark::State& state) {
  const auto& qs = configurations<R>();
  hudor::TipJacobian<R> j;
  std::size_t i = 0;
  for (auto _ : state) {
    R::tip_jacobian(qs[i++ % k_configurations], j);
    benchmark::DoNotOptimize(j.data());
    benchmark::ClobberMemory();
  }
}

template <class R, class Scalar = double>
void BM_TipPositionsAndJacobian(benchmark::State& state) {
  std::vector<hudor::Configuration<R, Scalar>> qs;
  for (const auto& q : configurations<R>()) qs.push_back(q.template cast<Scalar>());
  hudor::TipPositions<R, Scalar> p;
  hudor::TipJacobian<R, Scalar> j;
  std::size_t i = 0;
  for (auto _ : state) {
    R::tip_positions_and_jacobian(qs[i++ % k_configurations], p, j);
    benchmark::DoNotOptimize(p.data());
    benchmark::DoNotOptimize(j.data());
    benchmark::ClobberMemory();
  }
}

// The per-tip functions cycle through the tips.
template <class R>
void BM_TipPose(benchmark::State& state) {
  const auto& qs = configurations<R>();
  Eigen::Isometry3d pose;
  std::size_t i = 0;
  for (auto _ : state) {
    R::tip_pose(qs[i % k_configurations], static_cast<int>(i % R::num_tips), pose);
    ++i;
    benchmark::DoNotOptimize(pose.data());
    benchmark::ClobberMemory();
  }
}

template <class R>
void BM_TipFrameJacobian(benchmark::State& state) {
  const auto& qs = configurations<R>();
  hudor::FrameJacobian<R> j;
  std::size_t i = 0;
  for (auto _ : state) {
    R::tip_frame_jacobian(qs[i % k_configurations], static_cast<int>(i % R::num_tips), j);
    ++i;
    benchmark::DoNotOptimize(j.data());
    benchmark::ClobberMemory();
  }
}

// A tip's pose and frame Jacobian: the fused tip_pose(q, tip, pose, J_pose_q) where the model has it,
// else (the baseline) tip_pose and tip_frame_jacobian one after the other.
template <class R>
void BM_TipPoseAndFrameJacobian(benchmark::State& state) {
  const auto& qs = configurations<R>();
  Eigen::Isometry3d pose;
  hudor::FrameJacobian<R> j;
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& q = qs[i % k_configurations];
    const int tip = static_cast<int>(i % R::num_tips);
    if constexpr (requires { R::tip_pose(q, tip, pose, j); }) {
      R::tip_pose(q, tip, pose, j);
    } else {
      R::tip_pose(q, tip, pose);
      R::tip_frame_jacobian(q, tip, j);
    }
    ++i;
    benchmark::DoNotOptimize(pose.data());
    benchmark::DoNotOptimize(j.data());
    benchmark::ClobberMemory();
  }
}

// Every generated-kinematics benchmark, for one model under the name suffix `impl`; the JACO2 arm's
// tool-frame pose and frame Jacobian (the pose IK's step) as BM_Arm*.
template <class R, class A>
void register_generated(const std::string& impl) {
  benchmark::RegisterBenchmark(("BM_TipPositions/" + impl).c_str(), BM_TipPositions<R>);
  benchmark::RegisterBenchmark(("BM_LinkPoses/" + impl).c_str(), BM_LinkPoses<R>);
  benchmark::RegisterBenchmark(("BM_TipJacobian/" + impl).c_str(), BM_TipJacobian<R>);
  benchmark::RegisterBenchmark(("BM_TipPositionsAndJacobian/" + impl).c_str(), BM_TipPositionsAndJacobian<R>);
  benchmark::RegisterBenchmark(("BM_TipPositionsAndJacobian/" + impl + "_float").c_str(),
                               BM_TipPositionsAndJacobian<R, float>);
  benchmark::RegisterBenchmark(("BM_TipPose/" + impl).c_str(), BM_TipPose<R>);
  benchmark::RegisterBenchmark(("BM_TipFrameJacobian/" + impl).c_str(), BM_TipFrameJacobian<R>);
  benchmark::RegisterBenchmark(("BM_TipPoseAndFrameJacobian/" + impl).c_str(), BM_TipPoseAndFrameJacobian<R>);
  benchmark::RegisterBenchmark(("BM_ArmTipPose/" + impl).c_str(), BM_TipPose<A>);
  benchmark::RegisterBenchmark(("BM_ArmTipPoseAndFrameJacobian/" + impl).c_str(), BM_TipPoseAndFrameJacobian<A>);
}

[[maybe_unused]] const bool k_registered = [] {
  register_generated<Robot, Arm>("hudor");
#ifdef HUDOR_BENCH_BASELINE
  register_generated<hudor::baseline::JacoAllegro, hudor::baseline::KinovaJ2n6s300>("hudor_baseline");
#endif
  return true;
}();

// The 22 joints' sin and cos: hudor::sincos against one libm call each.
void BM_Sincos22_hudor(benchmark::State& state) {
  const auto& qs = configurations();
  std::array<double, 22> x, s, c;
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& q = qs[i++ % k_configurations];
    for (int k = 0; k < 22; ++k) x[k] = q[k];
    hudor::sincos(x, s, c);
    benchmark::DoNotOptimize(s.data());
    benchmark::DoNotOptimize(c.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_Sincos22_hudor)->Name("BM_Sincos22/hudor");

void BM_Sincos22_libm(benchmark::State& state) {
  const auto& qs = configurations();
  std::array<double, 22> s, c;
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& q = qs[i++ % k_configurations];
    for (int k = 0; k < 22; ++k) {
      s[k] = std::sin(q[k]);
      c[k] = std::cos(q[k]);
    }
    benchmark::DoNotOptimize(s.data());
    benchmark::DoNotOptimize(c.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_Sincos22_libm)->Name("BM_Sincos22/libm");

#ifdef HUDOR_BENCH_WITH_KDL

// KDL's tree and one chain per tip, with the q index of every chain and tree joint.
struct Kdl {
  KDL::Tree tree;
  std::array<KDL::Chain, Robot::num_tips> chains;
  std::array<std::vector<int>, Robot::num_tips> chain_q;
  std::vector<int> tree_q;

  Kdl() {
    if (!kdl_parser::treeFromFile(HUDOR_SOURCE_DIR "/robots/jaco_allegro.urdf", tree)) std::abort();
    auto q_index = [](const std::string& joint) {
      for (int i = 0; i < Robot::dof; ++i)
        if (Robot::joint_names[i] == joint) return i;
      std::abort();
    };
    for (int t = 0; t < Robot::num_tips; ++t) {
      if (!tree.getChain(std::string(Robot::root_link), std::string(Robot::tip_names[t]), chains[t])) std::abort();
      for (const KDL::Segment& s : chains[t].segments)
        if (s.getJoint().getType() != KDL::Joint::None) chain_q[t].push_back(q_index(s.getJoint().getName()));
    }
    tree_q.resize(tree.getNrOfJoints());
    for (const auto& [name, element] : tree.getSegments()) {
      const KDL::Joint& j = GetTreeElementSegment(element).getJoint();
      if (j.getType() != KDL::Joint::None) tree_q[GetTreeElementQNr(element)] = q_index(j.getName());
    }
  }

  void to_chain(const hudor::Configuration<Robot>& q, int t, KDL::JntArray& x) const {
    for (std::size_t k = 0; k < chain_q[t].size(); ++k) x(k) = q[chain_q[t][k]];
  }
  void to_tree(const hudor::Configuration<Robot>& q, KDL::JntArray& x) const {
    for (std::size_t k = 0; k < tree_q.size(); ++k) x(k) = q[tree_q[k]];
  }
};

const Kdl& kdl() {
  static const Kdl k;
  return k;
}

struct ChainSolvers {
  std::vector<KDL::ChainFkSolverPos_recursive> fk;
  std::vector<KDL::ChainJntToJacSolver> jac;
  std::vector<KDL::JntArray> q;
  std::vector<KDL::Jacobian> j;
  explicit ChainSolvers(const Kdl& k) {
    for (int t = 0; t < Robot::num_tips; ++t) {
      fk.emplace_back(k.chains[t]);
      jac.emplace_back(k.chains[t]);
      q.emplace_back(k.chains[t].getNrOfJoints());
      j.emplace_back(k.chains[t].getNrOfJoints());
    }
  }
};

void BM_TipPositions_kdl(benchmark::State& state) {
  const auto& qs = configurations();
  const Kdl& k = kdl();
  ChainSolvers s(k);
  std::array<KDL::Frame, Robot::num_tips> f;
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& q = qs[i++ % k_configurations];
    for (int t = 0; t < Robot::num_tips; ++t) {
      k.to_chain(q, t, s.q[t]);
      s.fk[t].JntToCart(s.q[t], f[t]);
    }
    benchmark::DoNotOptimize(f.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_TipPositions_kdl)->Name("BM_TipPositions/kdl");

void BM_TipPositions_kdl_tree(benchmark::State& state) {
  const auto& qs = configurations();
  const Kdl& k = kdl();
  KDL::TreeFkSolverPos_recursive fk(k.tree);
  KDL::JntArray x(k.tree.getNrOfJoints());
  std::array<KDL::Frame, Robot::num_tips> f;
  std::array<std::string, Robot::num_tips> tips;
  for (int t = 0; t < Robot::num_tips; ++t) tips[t] = std::string(Robot::tip_names[t]);
  std::size_t i = 0;
  for (auto _ : state) {
    k.to_tree(qs[i++ % k_configurations], x);
    for (int t = 0; t < Robot::num_tips; ++t) fk.JntToCart(x, f[t], tips[t]);
    benchmark::DoNotOptimize(f.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_TipPositions_kdl_tree)->Name("BM_TipPositions/kdl_tree");

// All links: each chain's segment frames from one ChainFkSolverPos call per tip (the arm's links are
// computed once per chain), or TreeFkSolverPos once per link.
void BM_LinkPoses_kdl(benchmark::State& state) {
  const auto& qs = configurations();
  const Kdl& k = kdl();
  ChainSolvers s(k);
  std::array<std::vector<KDL::Frame>, Robot::num_tips> frames;
  for (int t = 0; t < Robot::num_tips; ++t) frames[t].resize(k.chains[t].getNrOfSegments());
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& q = qs[i++ % k_configurations];
    for (int t = 0; t < Robot::num_tips; ++t) {
      k.to_chain(q, t, s.q[t]);
      s.fk[t].JntToCart(s.q[t], frames[t]);
    }
    benchmark::DoNotOptimize(frames.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_LinkPoses_kdl)->Name("BM_LinkPoses/kdl");

void BM_LinkPoses_kdl_tree(benchmark::State& state) {
  const auto& qs = configurations();
  const Kdl& k = kdl();
  KDL::TreeFkSolverPos_recursive fk(k.tree);
  KDL::JntArray x(k.tree.getNrOfJoints());
  std::array<KDL::Frame, Robot::num_links> f;
  std::array<std::string, Robot::num_links> links;
  for (int l = 0; l < Robot::num_links; ++l) links[l] = std::string(Robot::link_names[l]);
  std::size_t i = 0;
  for (auto _ : state) {
    k.to_tree(qs[i++ % k_configurations], x);
    for (int l = 0; l < Robot::num_links; ++l) fk.JntToCart(x, f[l], links[l]);
    benchmark::DoNotOptimize(f.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_LinkPoses_kdl_tree)->Name("BM_LinkPoses/kdl_tree");

void BM_TipJacobian_kdl(benchmark::State& state) {
  const auto& qs = configurations();
  const Kdl& k = kdl();
  ChainSolvers s(k);
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& q = qs[i++ % k_configurations];
    for (int t = 0; t < Robot::num_tips; ++t) {
      k.to_chain(q, t, s.q[t]);
      s.jac[t].JntToJac(s.q[t], s.j[t]);
    }
    benchmark::DoNotOptimize(s.j.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_TipJacobian_kdl)->Name("BM_TipJacobian/kdl");

void BM_TipJacobian_kdl_tree(benchmark::State& state) {
  const auto& qs = configurations();
  const Kdl& k = kdl();
  KDL::TreeJntToJacSolver jac(k.tree);
  KDL::JntArray x(k.tree.getNrOfJoints());
  std::vector<KDL::Jacobian> j(Robot::num_tips, KDL::Jacobian(k.tree.getNrOfJoints()));
  std::array<std::string, Robot::num_tips> tips;
  for (int t = 0; t < Robot::num_tips; ++t) tips[t] = std::string(Robot::tip_names[t]);
  std::size_t i = 0;
  for (auto _ : state) {
    k.to_tree(qs[i++ % k_configurations], x);
    for (int t = 0; t < Robot::num_tips; ++t) jac.JntToJac(x, j[t], tips[t]);
    benchmark::DoNotOptimize(j.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_TipJacobian_kdl_tree)->Name("BM_TipJacobian/kdl_tree");

void BM_TipPositionsAndJacobian_kdl(benchmark::State& state) {
  const auto& qs = configurations();
  const Kdl& k = kdl();
  ChainSolvers s(k);
  std::array<KDL::Frame, Robot::num_tips> f;
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& q = qs[i++ % k_configurations];
    for (int t = 0; t < Robot::num_tips; ++t) {
      k.to_chain(q, t, s.q[t]);
      s.fk[t].JntToCart(s.q[t], f[t]);
      s.jac[t].JntToJac(s.q[t], s.j[t]);
    }
    benchmark::DoNotOptimize(f.data());
    benchmark::DoNotOptimize(s.j.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_TipPositionsAndJacobian_kdl)->Name("BM_TipPositionsAndJacobian/kdl");

void BM_TipPoseAndFrameJacobian_kdl(benchmark::State& state) {
  const auto& qs = configurations();
  const Kdl& k = kdl();
  ChainSolvers s(k);
  KDL::Frame f;
  std::size_t i = 0;
  for (auto _ : state) {
    const int t = static_cast<int>(i % Robot::num_tips);
    k.to_chain(qs[i % k_configurations], t, s.q[t]);
    s.fk[t].JntToCart(s.q[t], f);
    s.jac[t].JntToJac(s.q[t], s.j[t]);
    ++i;
    benchmark::DoNotOptimize(&f);
    benchmark::DoNotOptimize(s.j[t].data.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_TipPoseAndFrameJacobian_kdl)->Name("BM_TipPoseAndFrameJacobian/kdl");

#endif

}  // namespace

BENCHMARK_MAIN();
