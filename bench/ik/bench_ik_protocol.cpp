// hudor-bench-ik-protocol: the JACO2 j2n6s300 6-DOF pose IK under the TRAC-IK benchmark protocol
// (trac_ik_examples ik_tests.cpp): random reachable poses (FK of configurations uniform within
// the limits; continuous joints in [-pi, pi)), seed at mid-limits (continuous joints: 0),
// tolerance 1e-5, a 5 ms timeout per pose, failures counted with their time. One JSON object a
// line per solver:
//   {"solver": ..., "poses": N, "solve_rate": fraction, "mean_us": ..., ...}
//
// "self_reported_rate" is the solver's own verdict, for comparison. Success, the same test for every solver: the solver says so, the returned q is within the
// joint limits and, by hudor's FK, every component of the pose error (KDL::diff: position in m,
// rotation vector in rad) is at most 1e-5 (KDL's Equal(twist, 0, eps), TRAC-IK's criterion).
// Solvers:
//  - hudor_dls: DampedLeastSquaresIk::solve_pose, 25 iterations per attempt, then random
//    restarts (uniform within the limits) until the 5 ms are spent, as TRAC-IK does.
//  - hudor_gd: GradientDescentIk::solve_pose with learning rate 1 (a full pseudo-inverse step:
//    the paper's 1e-2 cannot reach 1e-5), 25 iterations per attempt, the same restarts.
//  - kdl_nr_jl: ChainIkSolverPos_NR_JL(pinv), as in TRAC-IK's benchmark: one iteration per call,
//    called again from its last result until it succeeds or the 5 ms are spent.
//  - kdl_lma: ChainIkSolverPos_LMA with unit weights L (its default down-weights rotation 100x),
//    eps 1e-5, called again from its last result until success or 5 ms. No joint limits: a
//    result outside them counts as a failure.
//
// Times (and the timeout) are wall-clock by default, as TRAC-IK measures; --clock cpu uses this
// thread's CPU time instead, so that other processes on a shared machine do not eat the budget.
//
// Usage: hudor-bench-ik-protocol [--poses N] [--timeout-ms T] [--seed S] [--clock wall|cpu] [--urdf FILE]

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <functional>
#include <limits>
#include <iostream>
#include <string>
#include <vector>

#include "hudor/retarget/damped_least_squares_ik.hpp"
#include "hudor/retarget/gradient_descent_ik.hpp"
#include "hudor/robots/kinova_j2n6s300.hpp"
#include "hudor/robots/hand_traits.hpp"

#ifdef HUDOR_HAVE_KDL
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/chainiksolverpos_nr_jl.hpp>
#include <kdl/chainiksolvervel_pinv.hpp>
#include <kdl/frames.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>
#endif

namespace {

using Robot = hudor::robots::KinovaJ2n6s300;
using Config = hudor::Configuration<Robot>;
using Clock = std::chrono::steady_clock;
constexpr double k_tolerance = 1e-5;

struct Settings {
  int poses = 10000;
  double timeout_ms = 5.0;
  std::uint64_t seed = 42;
  bool cpu_clock = false;  // --clock cpu: this thread's CPU time, robust to a loaded machine
  std::string urdf = std::string(HUDOR_SOURCE_DIR) + "/robots/kinova_j2n6s300.urdf";
};

[[noreturn]] void usage_error(const std::string& message) {
  std::cerr << "hudor-bench-ik-protocol: " << message
            << " (usage: hudor-bench-ik-protocol [--poses N] [--timeout-ms T] [--seed S] [--clock wall|cpu] [--urdf FILE])\n";
  std::exit(2);
}

Settings parse(int argc, char** argv) {
  Settings s;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (i + 1 >= argc) usage_error("missing value after " + arg);
    const std::string value = argv[++i];
    try {
      std::size_t used = 0;
      if (arg == "--poses") {
        s.poses = std::stoi(value, &used);
        if (s.poses <= 0) throw std::invalid_argument("");
      } else if (arg == "--timeout-ms") {
        s.timeout_ms = std::stod(value, &used);
        if (!(s.timeout_ms > 0)) throw std::invalid_argument("");
      } else if (arg == "--seed") {
        s.seed = std::stoull(value, &used);
      } else if (arg == "--clock") {
        if (value != "cpu" && value != "wall") throw std::invalid_argument("");
        s.cpu_clock = value == "cpu";
        used = value.size();
      } else if (arg == "--urdf") {
        s.urdf = value;
        used = value.size();
      } else {
        usage_error("unknown argument " + arg);
      }
      if (used != value.size()) throw std::invalid_argument("");
    } catch (const std::logic_error&) {
      usage_error("bad value for " + arg + ": '" + value + "'");
    }
  }
  return s;
}

// The TRAC-IK success test on hudor's FK.
bool within_tolerance(const Config& q, const Eigen::Isometry3d& target) {
  if (!hudor::retarget::JointBounds<Robot>::from_model().contains(q) || !q.allFinite()) return false;
  const Eigen::Matrix<double, 6, 1> e = hudor::retarget::pose_error<double>(target, Robot::tip_pose(q, 0));
  return e.cwiseAbs().maxCoeff() <= k_tolerance;
}

struct Tally {
  int poses = 0, solved = 0, self_reported = 0;
  double total_us = 0, solved_us = 0;
  std::vector<double> times_us;

  void add(bool reported, bool ok, double us) {
    ++poses;
    self_reported += reported;
    total_us += us;
    times_us.push_back(us);
    if (ok) {
      ++solved;
      solved_us += us;
    }
  }

  void print(const std::string& solver, const std::string& note) {
    std::sort(times_us.begin(), times_us.end());
    const double median = times_us.empty() ? 0 : times_us[times_us.size() / 2];
    std::printf(
        "{\"solver\": \"%s\", \"poses\": %d, \"solve_rate\": %.6f, \"mean_us\": %.3f, \"median_us\": %.3f, "
        "\"mean_solved_us\": %.3f, \"failures\": %d, \"self_reported_rate\": %.6f, \"note\": \"%s\"}\n",
        solver.c_str(), poses, poses ? double(solved) / poses : 0.0, poses ? total_us / poses : 0.0, median,
        solved ? solved_us / solved : 0.0, poses - solved, poses ? double(self_reported) / poses : 0.0, note.c_str());
    std::fflush(stdout);
  }
};

bool g_cpu_clock = false;

double now_us() {
  if (g_cpu_clock) {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return 1e6 * static_cast<double>(t.tv_sec) + 1e-3 * static_cast<double>(t.tv_nsec);
  }
  return std::chrono::duration<double, std::micro>(Clock::now().time_since_epoch()).count();
}

double elapsed_us(double start_us) { return now_us() - start_us; }

}  // namespace

int main(int argc, char** argv) {
  const Settings settings = parse(argc, argv);
  const double timeout_us = 1e3 * settings.timeout_ms;
  g_cpu_clock = settings.cpu_clock;

  hudor::SplitMix64 rng(settings.seed);
  const auto bounds = hudor::retarget::JointBounds<Robot>::from_model();
  std::vector<Config> truth(settings.poses);
  std::vector<Eigen::Isometry3d> targets(settings.poses);
  for (int i = 0; i < settings.poses; ++i) {
    truth[i] = hudor::random_configuration<Robot>(bounds.lower, bounds.upper, rng);
    targets[i] = Robot::tip_pose(truth[i], 0);
  }
  const Config seed = hudor::mid_limits<Robot>();

  const auto run_hudor = [&](const std::string& name, const std::string& note, const auto& ik) {
    Tally tally;
    for (int i = 0; i < settings.poses; ++i) {
      const double start = now_us();
      const auto r = ik.solve_pose(0, targets[i], seed);
      const double us = elapsed_us(start);
      const bool reported = r.status == hudor::retarget::IkStatus::converged;
      tally.add(reported, reported && within_tolerance(r.q, targets[i]), us);
    }
    tally.print(name, note);
  };
  hudor::retarget::RestartOptions restarts;
  restarts.max_restarts = 1 << 30;
  restarts.time_budget_us = timeout_us;
  restarts.budget_in_cpu_time = settings.cpu_clock;
  {
    hudor::retarget::DampedLeastSquaresOptions<Robot> o;
    o.position_tolerance_m = k_tolerance;
    o.orientation_tolerance_rad = k_tolerance;
    o.posture_gain = 0;
    o.max_iterations = 25;
    o.restarts = restarts;
    run_hudor("hudor_dls", "weighted LM, random restarts within the timeout",
              hudor::retarget::DampedLeastSquaresIk<Robot>(o));
  }
  {
    hudor::retarget::GradientDescentOptions<Robot> o;
    o.arm_learning_rate = 1.0;
    o.max_iterations = 25;
    o.tolerance_m = k_tolerance;
    o.orientation_tolerance_rad = k_tolerance;
    o.restarts = restarts;
    run_hudor("hudor_gd", "pinv steps at learning rate 1, random restarts within the timeout",
              hudor::retarget::GradientDescentIk<Robot>(o));
  }

#ifdef HUDOR_HAVE_KDL
  KDL::Tree tree;
  if (!kdl_parser::treeFromFile(settings.urdf, tree)) usage_error("cannot parse URDF " + settings.urdf);
  KDL::Chain chain;
  if (!tree.getChain(std::string(Robot::root_link), std::string(Robot::tip_names[0]), chain))
    usage_error("no chain " + std::string(Robot::root_link) + " -> " + std::string(Robot::tip_names[0]) + " in " +
                settings.urdf);
  if (chain.getNrOfJoints() != Robot::dof) usage_error("the KDL chain does not have 6 joints");
  KDL::JntArray q_min(Robot::dof), q_max(Robot::dof), kdl_seed(Robot::dof);
  for (int j = 0; j < Robot::dof; ++j) {
    q_min(j) = std::isfinite(Robot::lower_limits[j]) ? Robot::lower_limits[j] : std::numeric_limits<double>::lowest();
    q_max(j) = std::isfinite(Robot::upper_limits[j]) ? Robot::upper_limits[j] : std::numeric_limits<double>::max();
    kdl_seed(j) = seed[j];
  }
  const auto to_kdl = [](const Eigen::Isometry3d& t) {
    KDL::Frame f;
    for (int r = 0; r < 3; ++r) {
      f.p(r) = t.translation()(r);
      for (int c = 0; c < 3; ++c) f.M(r, c) = t.linear()(r, c);
    }
    return f;
  };
  const auto to_config = [](const KDL::JntArray& a) {
    Config q;
    for (int j = 0; j < Robot::dof; ++j) q[j] = a(j);
    return q;
  };
  const auto run_kdl = [&](const std::string& name, const std::string& note,
                           const std::function<int(const KDL::JntArray&, const KDL::Frame&, KDL::JntArray&)>& solve) {
    Tally tally;
    KDL::JntArray q(Robot::dof), result(Robot::dof);
    for (int i = 0; i < settings.poses; ++i) {
      const KDL::Frame target = to_kdl(targets[i]);
      const double start = now_us();
      result = kdl_seed;
      int rc = -1;
      do {
        q = result;
        rc = solve(q, target, result);
      } while (rc < 0 && elapsed_us(start) < timeout_us);
      const double us = elapsed_us(start);
      tally.add(rc >= 0, rc >= 0 && within_tolerance(to_config(result), targets[i]), us);
    }
    tally.print(name, note);
  };
  {
    KDL::ChainFkSolverPos_recursive fk(chain);
    KDL::ChainIkSolverVel_pinv vel(chain);
    KDL::ChainIkSolverPos_NR_JL nr_jl(chain, q_min, q_max, fk, vel, 1, k_tolerance);
    run_kdl("kdl_nr_jl", "one iteration per call, repeated until success or timeout (TRAC-IK benchmark)",
            [&](const KDL::JntArray& in, const KDL::Frame& f, KDL::JntArray& out) { return nr_jl.CartToJnt(in, f, out); });
  }
  {
    Eigen::Matrix<double, 6, 1> unit_weights = Eigen::Matrix<double, 6, 1>::Ones();
    KDL::ChainIkSolverPos_LMA lma(chain, unit_weights, k_tolerance, 500);
    run_kdl("kdl_lma", "unit weights, 500 iterations per call, repeated until success or timeout; no joint limits",
            [&](const KDL::JntArray& in, const KDL::Frame& f, KDL::JntArray& out) { return lma.CartToJnt(in, f, out); });
  }
#else
  std::cerr << "hudor-bench-ik-protocol: built without orocos-kdl, KDL solvers skipped\n";
#endif
  return 0;
}
