// Generated JacoAllegro kinematics against orocos-kdl, finite differences, AutoDiff and float.
#include <hudor/robots/jaco_allegro.hpp>

using Robot = hudor::robots::JacoAllegro;
#define HUDOR_ROBOT_NAME "JacoAllegro"
#define HUDOR_ROBOT_URDF "robots/jaco_allegro.urdf"
#include "robot_kinematics_tests.inc"
