// hudor-fk-demo: the four fingertip positions of the JACO2 + Allegro at its home pose, and the time
// per forward-kinematics call of the generated model.
//   hudor-fk-demo [calls]     (calls: 1 to 10^9; exit 2 for a bad argument)
// Home pose: the hand's joints at the middle of their limits; the arm at (4.80, 2.92, 1.00, 4.20,
// 1.45, 1.32) rad, elbow bent with the hand in front of and above the base.
#include <cerrno>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <hudor/core/app_main.hpp>
#include <hudor/kinematics/configuration.hpp>
#include <hudor/robots/jaco_allegro.hpp>

using Robot = hudor::robots::JacoAllegro;

namespace {

constexpr long k_max_calls = 1000000000;  // about a minute of the slower loop
constexpr const char* k_usage = "usage: hudor-fk-demo [calls] (1 to 1000000000, default 1000000)";

int run(int argc, char** argv) {
  long calls = 1000000;
  if (argc > 2) throw hudor::ArgumentError("one argument at most");
  if (argc == 2) {
    const std::string text = argv[1];
    if (text == "--help" || text == "-h") throw hudor::HelpRequested{};
    char* end = nullptr;
    errno = 0;
    calls = std::strtol(text.c_str(), &end, 10);
    if (text.empty() || *end != '\0' || errno != 0 || calls < 1 || calls > k_max_calls)
      throw hudor::ArgumentError("calls '" + text + "' is not an integer in [1, " + std::to_string(k_max_calls) + "]");
  }
  hudor::Configuration<Robot> home = hudor::mid_limits<Robot>();
  home.head<6>() << 4.80, 2.92, 1.00, 4.20, 1.45, 1.32;

  const hudor::TipPositions<Robot> tips = Robot::tip_positions(home);
  std::printf("JACO2 j2n6s300 + Allegro v4 (%d joints) at the home pose; fingertips in %s (m):\n", Robot::dof,
              std::string(Robot::root_link).c_str());
  for (int t = 0; t < Robot::num_tips; ++t)
    std::printf("  %-11s % .6f % .6f % .6f\n", std::string(Robot::tip_names[t]).c_str(), tips(0, t), tips(1, t), tips(2, t));

  // Time per call over a sweep of configurations near home (the inputs change every call).
  hudor::TipPositions<Robot> p;
  hudor::TipJacobian<Robot> j;
  hudor::Configuration<Robot> q = home;
  volatile double sink = 0.0;  // keeps the calls from being optimised away
  // Process CPU time, as Google Benchmark's CPU column: on a busy machine wall time counts others' work.
  auto time_ns = [&](auto&& call) {
    const std::clock_t start = std::clock();
    for (long i = 0; i < calls; ++i) {
      q[i % Robot::dof] += 1e-9;
      call();
      sink = sink + p(0, 0) + j(0, 0);
    }
    return 1e9 * static_cast<double>(std::clock() - start) / CLOCKS_PER_SEC / static_cast<double>(calls);
  };
  j.setZero();
  const double fk_ns = time_ns([&] { Robot::tip_positions(q, p); });
  const double fused_ns = time_ns([&] { Robot::tip_positions_and_jacobian(q, p, j); });
  std::printf("CPU time per call over %ld calls: tip positions %.0f ns, positions + stacked Jacobian %.0f ns\n", calls,
              fk_ns, fused_ns);
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return hudor::run_main("hudor-fk-demo", k_usage, argc, argv, run); }
