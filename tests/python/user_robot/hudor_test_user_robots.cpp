// A module of a user's own that binds two models with bind_robot: the planar arm, which
// hudor_test_user_robot binds too, and the JACO2, which hudor binds; neither is bound twice (each
// name refers to the class bound first).

#include "hudor/python/robot.hpp"
#include "hudor/robots/hand_traits.hpp"
#include "hudor/robots/kinova_j2n6s300.hpp"
#include "test/planar_arm.hpp"

PYBIND11_MODULE(hudor_test_user_robots, m) {
  pybind11::module_::import("hudor");
  pybind11::module_::import("hudor_test_user_robot");
  hudor::python::bind_robot<test::PlanarArm>(m, "PlanarArm");
  hudor::python::bind_robot<hudor::robots::KinovaJ2n6s300>(m, "Jaco");
}
