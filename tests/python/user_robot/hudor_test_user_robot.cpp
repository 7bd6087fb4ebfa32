// A user's own robot in Python with one macro: the model hudor_generate_robot made from
// planar_arm.urdf at build time becomes the module hudor_test_user_robot (class PlanarArm).

#include "hudor/python/robot.hpp"
#include "test/planar_arm.hpp"

HUDOR_PYTHON_ROBOT_MODULE(hudor_test_user_robot, test::PlanarArm)
