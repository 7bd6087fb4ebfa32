// Generated KinovaJ2n6s300 kinematics against orocos-kdl, finite differences, AutoDiff and float.
#include <hudor/robots/kinova_j2n6s300.hpp>

using Robot = hudor::robots::KinovaJ2n6s300;
#define HUDOR_ROBOT_NAME "KinovaJ2n6s300"
#define HUDOR_ROBOT_URDF "robots/kinova_j2n6s300.urdf"
#include "robot_kinematics_tests.inc"
