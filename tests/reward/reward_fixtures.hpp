#pragma once
// The committed fixtures of tests/reward (written by fixtures/make_fixtures.py).

#include <filesystem>
#include <string>

#include <Eigen/Core>

#include "hudor/tracking/npy.hpp"
#include "hudor_test_support.hpp"

namespace hudor::test {

inline std::filesystem::path reward_fixture(const std::string& name) {
  return source_dir() / "tests/reward/fixtures" / name;
}

// A float64 fixture as a matrix (1-D arrays become a column).
inline Eigen::MatrixXd load_reward_fixture(const std::string& name) {
  const auto array = tracking::npy::read(reward_fixture(name));
  const auto rows = array.shape.at(0);
  const auto cols = array.shape.size() > 1 ? array.shape[1] : 1;
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index i = 0; i < rows; ++i)
    for (Eigen::Index j = 0; j < cols; ++j) m(i, j) = array.value(i * cols + j);
  return m;
}

}  // namespace hudor::test
