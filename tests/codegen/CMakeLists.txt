# hudor-codegen: command line, bad input, golden headers, and a model generated at build time
# through hudor_generate_robot() checked against KDL, finite differences and a hand computation.
if(NOT TARGET hudor-codegen)
  return()
endif()

include(${PROJECT_SOURCE_DIR}/codegen/robots.cmake)
set(robot_specs)
foreach(robot IN LISTS HUDOR_ROBOTS)
  list(APPEND robot_specs "${robot}:${HUDOR_ROBOT_${robot}_CLASS}:${HUDOR_ROBOT_${robot}_TIPS}")
endforeach()
list(JOIN robot_specs "|" robot_specs)

hudor_add_test(hudor-test-codegen-cli SOURCES cli_test.cpp
  DEFINITIONS HUDOR_CODEGEN_EXE="$<TARGET_FILE:hudor-codegen>" "HUDOR_ROBOT_SPECS=\"${robot_specs}\"")
add_dependencies(hudor-test-codegen-cli hudor-codegen)

if(TARGET hudor_kdl_reference)
  hudor_add_test(hudor-test-codegen-model SOURCES generated_model_test.cpp LIBS hudor_kdl_reference
    DEFINITIONS HUDOR_TEST_ROBOT_URDF="${CMAKE_CURRENT_SOURCE_DIR}/test_robot.urdf")
  target_include_directories(hudor-test-codegen-model PRIVATE ${PROJECT_SOURCE_DIR}/tests/kinematics)
  hudor_generate_robot(hudor-test-codegen-model URDF test_robot.urdf
    TIPS tip_a tip_b tip_c rotor hand_tip NAME CodegenTestRobot NAMESPACE hudor::test
    OUTPUT hudor_test/codegen_test_robot.hpp)
endif()
