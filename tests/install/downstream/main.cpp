// A downstream program: includes a checked-in robot header and one it generated itself.
#include <cmath>
#include <cstdio>

#include <downstream/two_link.hpp>
#include <hudor/robots/jaco_allegro.hpp>

int main() {
  using Robot = hudor::robots::JacoAllegro;
  static_assert(hudor::RobotModel<Robot>);
  static_assert(Robot::dof == 22 && Robot::num_tips == 4);
  const Eigen::Matrix<double, Robot::dof, 1> q = Eigen::Matrix<double, Robot::dof, 1>::Constant(0.5);
  const auto tips = Robot::tip_positions(q);
  std::printf("jaco_allegro index tip at q = 0.5: %.6f %.6f %.6f\n", tips(0, 0), tips(1, 0), tips(2, 0));

  // The tip of the planar two-link arm is 1 m from the elbow: at shoulder 0, elbow 0 it sits at x = 1.
  const Eigen::Vector2d q2(0.0, 0.0);
  const auto p = downstream::TwoLink::tip_positions(q2);
  if (std::abs(p(0, 0) - 1.0) > 1e-12 || !tips.allFinite()) {
    std::printf("unexpected tip position %.17g\n", p(0, 0));
    return 1;
  }
  return 0;
}
