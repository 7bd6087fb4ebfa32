// Generated AllegroHandRight kinematics against orocos-kdl, finite differences, AutoDiff and float.
#include <hudor/robots/allegro_hand_right.hpp>

using Robot = hudor::robots::AllegroHandRight;
#define HUDOR_ROBOT_NAME "AllegroHandRight"
#define HUDOR_ROBOT_URDF "robots/allegro_hand_right.urdf"
#include "robot_kinematics_tests.inc"
