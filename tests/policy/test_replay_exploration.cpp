// Replay buffer n-step arithmetic, running statistics, the std schedule, OU exploration and the
// paper's exploration masks.

#include <catch2/catch.hpp>

#include <cmath>
#include <set>

#include "hudor/policy/exploration.hpp"
#include "hudor/policy/replay_buffer.hpp"
#include "hudor/policy/schedule.hpp"

using namespace hudor::policy;

namespace {

// One transition whose observation encodes its insertion index, so sampled columns can be traced.
void add(ReplayBuffer<double>& buffer, int index, double reward, bool terminal, bool end) {
  Eigen::Vector2d obs(index, 0.0);
  Eigen::Vector2d next(index + 1, 0.0);
  Eigen::Matrix<double, 1, 1> action;
  action << 0.1 * index;
  buffer.add(obs, action, reward, next, terminal, end);
}

}  // namespace

TEST_CASE("n-step returns stop at episode ends and terminals (worked by hand)", "[policy][replay]") {
  ReplayBuffer<double> buffer(2, 1, 100, 3, 0.5);
  add(buffer, 0, 1, false, false);
  add(buffer, 1, 2, false, false);
  add(buffer, 2, 3, false, false);
  add(buffer, 3, 4, false, true);  // time limit: bootstrap from its next_obs
  add(buffer, 4, 10, false, false);
  add(buffer, 5, 20, true, true);  // terminal: no bootstrap
  REQUIRE(buffer.num_sampleable() == 6);
  const struct {
    double reward, discount;
    int last, steps;
  } expected[] = {{1 + 0.5 * 2 + 0.25 * 3, 0.125, 2, 3}, {2 + 0.5 * 3 + 0.25 * 4, 0.125, 3, 3}, {3 + 0.5 * 4, 0.25, 3, 2},
                  {4, 0.5, 3, 1}, {10 + 0.5 * 20, 0.0, 5, 2}, {20, 0.0, 5, 1}};
  for (int t = 0; t < 6; ++t) {
    const NStepReturn r = buffer.nstep_return(t);
    INFO("t = " << t);
    CHECK(r.reward == Approx(expected[t].reward).epsilon(1e-15));
    CHECK(r.discount == expected[t].discount);
    CHECK(r.last == expected[t].last);
    CHECK(r.steps == expected[t].steps);
  }
}

TEST_CASE("the last n-1 steps of an unfinished episode are not sampled until their window is complete",
          "[policy][replay]") {
  ReplayBuffer<double> buffer(2, 1, 100, 3, 0.5);
  add(buffer, 0, 1, false, true);
  CHECK(buffer.num_sampleable() == 1);
  add(buffer, 1, 7, false, false);
  CHECK(buffer.num_sampleable() == 1);
  add(buffer, 2, 8, false, false);
  CHECK(buffer.num_sampleable() == 1);
  add(buffer, 3, 9, false, false);
  CHECK(buffer.num_sampleable() == 2);
  const NStepReturn r = buffer.nstep_return(1);
  CHECK(r.reward == Approx(7 + 0.5 * 8 + 0.25 * 9));
  CHECK(r.discount == 0.125);
  add(buffer, 4, 1, false, true);
  CHECK(buffer.num_sampleable() == 5);
}

TEST_CASE("a full ring overwrites the oldest transitions", "[policy][replay]") {
  ReplayBuffer<double> buffer(2, 1, 4, 1, 0.9);
  for (int i = 0; i < 6; ++i) add(buffer, i, i, false, false);
  CHECK(buffer.size() == 4);
  for (int t = 0; t < 4; ++t) {
    CHECK(buffer.obs(t)[0] == t + 2);
    CHECK(buffer.reward(t) == t + 2);
  }
}

TEST_CASE("sampling is reproducible from the seed and only returns complete windows", "[policy][replay]") {
  ReplayBuffer<double> buffer(2, 1, 50, 3, 0.5);
  for (int i = 0; i < 30; ++i) add(buffer, i, i, false, i % 7 == 6);  // 30 steps, episodes of 7, last unfinished
  const Eigen::Index valid = buffer.num_sampleable();
  CHECK(valid == 28);  // steps 28 and 29 of the unfinished episode wait for step 30
  ReplayBatch<double> a(2, 1, 256);
  ReplayBatch<double> b(2, 1, 256);
  Rng r1(5);
  Rng r2(5);
  buffer.sample(r1, 256, a, nullptr);
  buffer.sample(r2, 256, b, nullptr);
  CHECK(a.obs == b.obs);
  CHECK(a.reward == b.reward);
  std::set<int> seen;
  for (Eigen::Index j = 0; j < 256; ++j) {
    const int t = static_cast<int>(a.obs(0, j));
    seen.insert(t);
    REQUIRE(t < valid);
    const NStepReturn ret = buffer.nstep_return(t);
    CHECK(a.reward(0, j) == ret.reward);
    CHECK(a.discount(0, j) == ret.discount);
    CHECK(a.next_obs(0, j) == ret.last + 1);  // next_obs of the window's last step
    CHECK(a.action(0, j) == Approx(0.1 * t));
  }
  CHECK(seen.size() > 20);  // 256 draws over 28 indices reach nearly all of them
}

TEST_CASE("running statistics match the sample mean and standard deviation", "[policy][replay]") {
  Rng rng(3);
  RunningStats<double> stats(3);
  Eigen::MatrixXd xs(3, 500);
  for (int j = 0; j < 500; ++j) {
    xs.col(j) << 2.0 + rng.normal(), -1.0 + 3.0 * rng.normal(), 5.0;  // the last feature is constant
    stats.update(xs.col(j));
  }
  const Eigen::VectorXd mean = xs.rowwise().mean();
  const Eigen::VectorXd sd = ((xs.colwise() - mean).array().square().rowwise().mean()).sqrt();
  CHECK((stats.mean() - mean).cwiseAbs().maxCoeff() < 1e-12);
  CHECK((stats.stddev() - sd).cwiseAbs().maxCoeff() < 1e-12);
  Eigen::Vector3d z;
  stats.normalize(xs.col(0), z);
  CHECK(z[0] == Approx((xs(0, 0) - mean[0]) / sd[0]));
  CHECK(z[2] == Approx(0.0).margin(1e-12));  // constant features are centred, not divided by zero
}

TEST_CASE("std schedules parse constants and linear ramps", "[policy][schedule]") {
  const StdSchedule c = StdSchedule::parse("0.1");
  CHECK(c(0) == 0.1);
  CHECK(c(1'000'000) == 0.1);
  const StdSchedule l = StdSchedule::parse(" linear(1.0, 0.1, 500000) ");
  CHECK(l(0) == 1.0);
  CHECK(l(250000) == Approx(0.55));
  CHECK(l(500000) == Approx(0.1));
  CHECK(l(900000) == Approx(0.1));
  CHECK(StdSchedule::parse(l.to_string())(250000) == Approx(0.55));
}

TEST_CASE("bad schedule strings are rejected with a message naming the string", "[policy][schedule]") {
  for (const char* bad : {"", "abc", "0.1x", "-0.2", "nan", "linear(1.0,0.1)", "linear(1.0,0.1,0)", "linear(1,0.1,5.5)",
                          "linear 1,0.1,5", "linear(1,0.1,5,6)", "linear(a,0.1,5)", "exp(1,2,3)"}) {
    INFO("schedule '" << bad << "'");
    CHECK_THROWS_AS(StdSchedule::parse(bad), PolicyError);
    try {
      StdSchedule::parse(bad);
    } catch (const PolicyError& e) {
      CHECK(std::string(e.what()).find(std::string("'") + bad + "'") != std::string::npos);
    }
  }
}

TEST_CASE("OU noise reverts to its mean at rate theta", "[policy][exploration]") {
  // E[x_t] = x0 (1 - theta dt)^t. 1000 chains x 12 axes from x0 = 0.1, sigma 0.01, t = 1000:
  // expected mean 0.0223, standard error of the sample mean 1.6e-4; tolerance 8e-4 (5 SE).
  Rng rng(7);
  const int chains = 1000;
  const int steps = 1000;
  double sum = 0.0;
  for (int c = 0; c < chains; ++c) {
    OuNoise<double, 12> ou(0.01);
    ou.set_previous(Eigen::Matrix<double, 12, 1>::Constant(0.1));
    for (int t = 0; t < steps; ++t) ou.step(rng);
    sum += ou.value().sum();
  }
  const double mean = sum / (12.0 * chains);
  CHECK(std::abs(mean - 0.1 * std::pow(1 - 0.15 * 0.01, steps)) < 8e-4);
}

TEST_CASE("OU noise has stationary variance sigma^2 / (2 theta)", "[policy][exploration]") {
  // 12 axes, 10k burn-in steps (15 time constants), then 400k steps. The lag-1 correlation is
  // 1 - theta dt, so each axis has about 400k * theta dt / 2 = 300 effective samples; pooled over
  // 12 axes the variance's relative standard error is sqrt(2 / 3600) = 2.4%. Tolerance 10% (4 SE);
  // the discrete recursion's exact variance sigma^2 / (2 theta - theta^2 dt) is only 0.08% larger.
  Rng rng(8);
  const double sigma = 0.01;
  OuNoise<double, 12> ou(sigma);
  for (int t = 0; t < 10000; ++t) ou.step(rng);
  double sq = 0.0;
  const int n = 400000;
  for (int t = 0; t < n; ++t) sq += ou.step(rng).squaredNorm();
  const double variance = sq / (12.0 * n);
  CHECK(variance == Approx(sigma * sigma / (2 * 0.15)).epsilon(0.10));
}

TEST_CASE("OU reset returns the process to zero", "[policy][exploration]") {
  Rng rng(9);
  OuNoise<float, 12> ou(0.05f);
  for (int t = 0; t < 10; ++t) ou.step(rng);
  CHECK(ou.value().norm() > 0);
  ou.reset();
  CHECK(ou.value().norm() == 0);
}

TEST_CASE("scheduled OU halves the process while exploring and re-anchors to the policy every k steps",
          "[policy][exploration]") {
  ScheduledOuNoise<double, 12> sched(0.01, 5000);
  CHECK(sched.period(5000) == 2);
  CHECK(sched.period(9999) == 2);
  CHECK(sched.period(10000) == 3);
  ScheduledOuNoise<double, 12> short_expl(0.01, 500);  // below 1000 steps the period grows every 1000 steps
  CHECK(short_expl.period(1499) == 2);
  CHECK(short_expl.period(1500) == 3);

  Rng a(1);
  Rng b(1);
  OuNoise<double, 12> reference(0.01);
  const Eigen::Matrix<double, 12, 1> policy = Eigen::Matrix<double, 12, 1>::Constant(0.004);
  for (int step = 0; step < 5; ++step) {
    const auto x = sched.explore(policy, step, step, a);
    CHECK((x - 0.5 * reference.step(b)).norm() < 1e-15);
  }
  // Past exploration with k = 2: even episode steps re-anchor and take one OU step, odd ones pass.
  const auto anchored = sched.explore(policy, 6000, 4, a);
  reference.set_previous(policy);
  CHECK((anchored - reference.step(b)).norm() < 1e-15);
  CHECK(sched.explore(policy, 6001, 5, a) == policy);
  // Episode step 0 resets the process before stepping.
  const auto first = sched.explore(policy, 1, 0, a);
  reference.reset();
  CHECK((first - 0.5 * reference.step(b)).norm() < 1e-15);
}

TEST_CASE("a stationary start draws the process from its stationary distribution and it holds through an episode",
          "[policy][exploration]") {
  // 4000 episodes x 12 axes: the first value's variance (the discrete recursion's exact
  // sigma^2 / (2 theta - theta^2 dt), halved in amplitude while exploring) within 5 %
  // (standard error 0.9 %); after 25 more steps each axis still correlates with its start by
  // (1 - theta dt)^25 = 0.963 (within 0.02).
  const double sigma = 0.01, theta = 0.15, dt = 0.01;
  ScheduledOuNoise<double, 12> sched(sigma, 1000000, theta, dt, OuStart::stationary);
  Rng rng(5);
  const Eigen::Matrix<double, 12, 1> policy = Eigen::Matrix<double, 12, 1>::Zero();
  double sq0 = 0, sq25 = 0, cross = 0;
  const int episodes = 4000;
  for (int e = 0; e < episodes; ++e) {
    const Eigen::Matrix<double, 12, 1> first = sched.explore(policy, 0, 0, rng);
    Eigen::Matrix<double, 12, 1> last = first;
    for (int t = 1; t <= 25; ++t) last = sched.explore(policy, t, t, rng);
    sq0 += first.squaredNorm();
    sq25 += last.squaredNorm();
    cross += first.dot(last);
  }
  const double stationary = sigma * sigma / (2 * theta - theta * theta * dt);
  CHECK(sq0 / (12.0 * episodes) == Approx(0.25 * stationary).epsilon(0.05));
  CHECK(cross / std::sqrt(sq0 * sq25) == Approx(std::pow(1 - theta * dt, 25)).margin(0.02));
  // The reference's start stays at zero.
  ScheduledOuNoise<double, 12> zero(sigma, 1000000, theta, dt, OuStart::zero);
  Rng a(5), b(5);
  OuNoise<double, 12> reference(sigma, theta, dt);
  CHECK((zero.explore(policy, 0, 0, a) - 0.5 * reference.step(b)).norm() < 1e-15);
}

TEST_CASE("an exploration mask indexes each fingertip's x, y, z, for any number of tips", "[policy][exploration]") {
  static_assert(fingertip_axes<4> == 12 && fingertip_axes<3> == 9);
  CHECK(fingertip_axis(0, 0) == 0);
  CHECK(fingertip_axis(2, 1) == 7);
  CHECK(fingertip_axis(3, 2) == 11);
  ExplorationMask<3> three{};
  three[static_cast<std::size_t>(fingertip_axis(0, 2))] = true;  // tip 0's z
  three[static_cast<std::size_t>(fingertip_axis(2, 0))] = true;  // tip 2's x
  const Eigen::Matrix<double, 9, 1> v = mask_vector<double>(three);
  Eigen::Matrix<double, 9, 1> expected = Eigen::Matrix<double, 9, 1>::Zero();
  expected[2] = expected[6] = 1.0;
  CHECK(v == expected);
}
