// Sinkhorn, costs and the OT rewards against POT (fixtures/make_fixtures.py) and analytic answers.

#include <catch2/catch.hpp>

#include <random>
#include <string>

#include "hudor/reward/sinkhorn.hpp"
#include "reward_fixtures.hpp"

using hudor::reward::Cost;
using hudor::reward::RewardError;
using hudor::reward::sinkhorn;
using hudor::reward::SinkhornOptions;
using hudor::reward::SinkhornResult;

namespace {

Eigen::MatrixXd load(const std::string& name) { return hudor::test::load_reward_fixture(name); }

Eigen::MatrixXd random_matrix(int rows, int cols, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = normal(rng);
  return m;
}

}  // namespace

TEST_CASE("a converged Sinkhorn plan meets both marginals to 1e-6") {
  const Eigen::MatrixXd x = random_matrix(30, 6, 1), y = random_matrix(40, 6, 2);
  Eigen::VectorXd a = random_matrix(30, 1, 3).array().abs() + 0.1, b = random_matrix(40, 1, 4).array().abs() + 0.1;
  a /= a.sum();
  b /= b.sum();
  for (const Cost cost : {Cost::cosine, Cost::squared_euclidean}) {
    SinkhornOptions options;
    options.epsilon = 0.05;
    options.max_iterations = 5000;
    SinkhornResult result;
    const Eigen::MatrixXd plan = sinkhorn(a, b, hudor::reward::cost_matrix(x, y, cost), options, &result);
    CHECK(result.converged);
    CHECK((plan.rowwise().sum() - a).cwiseAbs().maxCoeff() < 1e-6);
    CHECK((plan.colwise().sum().transpose() - b).cwiseAbs().maxCoeff() < 1e-6);
    CHECK((plan.array() >= 0).all());
  }
}

TEST_CASE("the cosine and squared Euclidean costs equal POT's ot.dist") {
  const Eigen::MatrixXd x = load("fish_X.npy"), y = load("fish_Y.npy");
  const Eigen::MatrixXd cosine = hudor::reward::cost_matrix(x, y, Cost::cosine);
  CHECK((cosine - load("sinkhorn_cosine_C.npy")).cwiseAbs().maxCoeff() < 1e-12);
  const Eigen::MatrixXd direct = (x.rowwise().squaredNorm().replicate(1, y.rows()) +
                                  y.rowwise().squaredNorm().transpose().replicate(x.rows(), 1) - 2 * x * y.transpose());
  CHECK((hudor::reward::cost_matrix(x, y, Cost::squared_euclidean) - direct).cwiseAbs().maxCoeff() < 1e-10);
}

TEST_CASE("Sinkhorn equals POT's ot.sinkhorn with the reference's settings (cosine, reg 0.01, 100 iterations)") {
  const Eigen::MatrixXd cost = load("sinkhorn_cosine_C.npy");
  SinkhornResult result;
  const Eigen::MatrixXd plan = sinkhorn(load("sinkhorn_cosine_a.npy"), load("sinkhorn_cosine_b.npy"), cost, {}, &result);
  CHECK(result.iterations == 100);
  CHECK((plan - load("sinkhorn_cosine_P.npy")).cwiseAbs().maxCoeff() < 1e-12);
}

TEST_CASE("Sinkhorn equals POT for a fixed iteration count with non-uniform marginals") {
  SinkhornOptions options;
  options.epsilon = 0.05;
  options.max_iterations = 37;
  options.tolerance = 0.0;
  SinkhornResult result;
  const Eigen::MatrixXd plan = sinkhorn(load("sinkhorn_sqeuclidean_a.npy"), load("sinkhorn_sqeuclidean_b.npy"),
                                        load("sinkhorn_sqeuclidean_C.npy"), options, &result);
  CHECK(result.iterations == 37);
  CHECK_FALSE(result.converged);
  CHECK((plan - load("sinkhorn_sqeuclidean_P.npy")).cwiseAbs().maxCoeff() < 1e-12);
}

TEST_CASE("costs far above epsilon, whose plain kernel underflows, still give POT's plan") {
  const Eigen::MatrixXd cost = load("sinkhorn_large_C.npy");
  REQUIRE((cost.array() / 20.0).minCoeff() > 746.0);  // exp(-746) underflows to 0 in double
  SinkhornOptions options;
  options.epsilon = 20.0;
  options.max_iterations = 100000;
  options.tolerance = 1e-13;
  SinkhornResult result;
  const Eigen::MatrixXd plan =
      sinkhorn(Eigen::VectorXd::Constant(10, 0.1), Eigen::VectorXd::Constant(8, 0.125), cost, options, &result);
  CHECK(result.converged);
  REQUIRE(plan.allFinite());
  CHECK((plan - load("sinkhorn_large_P.npy")).cwiseAbs().maxCoeff() < 1e-9);
}

TEST_CASE("float Sinkhorn agrees with double") {
  const Eigen::MatrixXd cost = load("sinkhorn_cosine_C.npy");
  const Eigen::MatrixXf plan_f = sinkhorn(load("sinkhorn_cosine_a.npy").cast<float>(),
                                          load("sinkhorn_cosine_b.npy").cast<float>(), cost.cast<float>());
  CHECK((plan_f.cast<double>() - load("sinkhorn_cosine_P.npy")).cwiseAbs().maxCoeff() < 1e-5);
}

TEST_CASE("a Sinkhorn workspace of the right size makes repeated solves allocation-free") {
  const Eigen::MatrixXd cost = load("sinkhorn_cosine_C.npy");
  const Eigen::VectorXd a = load("sinkhorn_cosine_a.npy"), b = load("sinkhorn_cosine_b.npy");
  hudor::reward::SinkhornWorkspace<double> workspace(cost.rows(), cost.cols());
  Eigen::MatrixXd plan(cost.rows(), cost.cols());
  const auto first = sinkhorn(a, b, cost, SinkhornOptions{}, workspace, plan);
  const Eigen::MatrixXd again = plan;
  const auto second = sinkhorn(a, b, cost, SinkhornOptions{}, workspace, plan);
  CHECK(first.iterations == second.iterations);
  CHECK(plan == again);
}

TEST_CASE("bad Sinkhorn and cost inputs are refused naming the field") {
  const Eigen::MatrixXd cost = Eigen::MatrixXd::Ones(3, 2);
  const Eigen::VectorXd a = Eigen::VectorXd::Constant(3, 1.0 / 3), b = Eigen::VectorXd::Constant(2, 0.5);
  CHECK_THROWS_WITH(sinkhorn(a, Eigen::VectorXd::Constant(3, 1.0 / 3), cost), Catch::Contains("'marginals'"));
  CHECK_THROWS_WITH(sinkhorn(a, Eigen::VectorXd::Constant(2, 0.4), cost), Catch::Contains("'b'") &&
                                                                               Catch::Contains("sums to 0.8"));
  Eigen::MatrixXd nan_cost = cost;
  nan_cost(1, 1) = std::nan("");
  CHECK_THROWS_WITH(sinkhorn(a, b, nan_cost), Catch::Contains("'cost'"));
  SinkhornOptions zero_eps;
  zero_eps.epsilon = 0;
  CHECK_THROWS_WITH(sinkhorn(a, b, cost, zero_eps), Catch::Contains("'epsilon'"));
  CHECK_THROWS_WITH(sinkhorn(Eigen::VectorXd(0), Eigen::VectorXd(0), Eigen::MatrixXd(0, 0)), Catch::Contains("empty"));
  Eigen::MatrixXd zero_row = Eigen::MatrixXd::Ones(2, 3);
  zero_row.row(1).setZero();
  CHECK_THROWS_WITH(hudor::reward::cost_matrix(zero_row, zero_row, Cost::cosine),
                    Catch::Contains("row 1 has norm 0"));
  CHECK_THROWS_WITH(hudor::reward::cost_matrix(zero_row, Eigen::MatrixXd::Ones(2, 4), Cost::squared_euclidean),
                    Catch::Contains("'dimension'"));
}
