# scripts/pipeline.sh with stand-ins for the apps (bash only).
hudor_add_test(hudor_test_pipeline_script SOURCES test_pipeline_script.cpp)

# The example apps run end to end (hudor-make-demo -> hudor-replay; -> hudor-train -> hudor-eval). The apps are defined in
# examples/, which the top level adds after tests/, so the test is declared once the whole tree
# has been read (deferred to the end of the top-level directory; arguments and variables of a
# deferred call are evaluated then, hence the absolute source path) and only if both apps exist.
function(hudor_add_app_tests)
  if(TARGET hudor-replay AND TARGET hudor-make-demo)
    # Imported targets are scoped to the directory that found them: find them again here.
    find_package(Catch2 2.13 REQUIRED)
    include(Catch)
    find_package(nlohmann_json 3 REQUIRED)
    hudor_add_test(hudor_test_apps SOURCES ${PROJECT_SOURCE_DIR}/tests/apps/test_apps.cpp LIBS nlohmann_json::nlohmann_json
      DEFINITIONS HUDOR_REPLAY_EXE="$<TARGET_FILE:hudor-replay>" HUDOR_MAKE_DEMO_EXE="$<TARGET_FILE:hudor-make-demo>")
    add_dependencies(hudor_test_apps hudor-replay hudor-make-demo)
  endif()
  if(TARGET hudor-train AND TARGET hudor-eval AND TARGET hudor-make-demo)
    find_package(Catch2 2.13 REQUIRED)
    include(Catch)
    find_package(nlohmann_json 3 REQUIRED)
    hudor_add_test(hudor_test_train_eval SOURCES ${PROJECT_SOURCE_DIR}/tests/apps/test_train_eval.cpp LIBS nlohmann_json::nlohmann_json
      DEFINITIONS HUDOR_TRAIN_EXE="$<TARGET_FILE:hudor-train>" HUDOR_EVAL_EXE="$<TARGET_FILE:hudor-eval>"
                  HUDOR_MAKE_DEMO_EXE="$<TARGET_FILE:hudor-make-demo>")
    add_dependencies(hudor_test_train_eval hudor-train hudor-eval hudor-make-demo)
  endif()
  if(TARGET hudor-gap AND TARGET hudor-make-demo AND TARGET hudor-eval)
    find_package(Catch2 2.13 REQUIRED)
    include(Catch)
    find_package(nlohmann_json 3 REQUIRED)
    hudor_add_test(hudor_test_gap SOURCES ${PROJECT_SOURCE_DIR}/tests/apps/test_gap.cpp LIBS nlohmann_json::nlohmann_json
      DEFINITIONS HUDOR_GAP_EXE="$<TARGET_FILE:hudor-gap>" HUDOR_MAKE_DEMO_EXE="$<TARGET_FILE:hudor-make-demo>"
                  HUDOR_EVAL_EXE="$<TARGET_FILE:hudor-eval>" HUDOR_TRAIN_EXE="$<TARGET_FILE:hudor-train>")
    add_dependencies(hudor_test_gap hudor-gap hudor-make-demo hudor-eval hudor-train)
  endif()
  # hudor-calibrate on a synthetic capture folder (tests/retarget/synthetic_calibration_capture.hpp).
  if(TARGET hudor-calibrate)
    find_package(Catch2 2.13 REQUIRED)
    include(Catch)
    find_package(nlohmann_json 3 REQUIRED)
    set(calibrate_with_ros 0)  # hudor-calibrate --live (examples/hudor_calibrate/CMakeLists.txt)
    if(TARGET hudor::ros)
      set(calibrate_with_ros 1)
    endif()
    hudor_add_test(hudor_test_calibrate SOURCES ${PROJECT_SOURCE_DIR}/tests/apps/test_calibrate.cpp LIBS hudor::vision nlohmann_json::nlohmann_json
      DEFINITIONS HUDOR_CALIBRATE_EXE="$<TARGET_FILE:hudor-calibrate>" HUDOR_CALIBRATE_WITH_ROS=${calibrate_with_ros})
    target_include_directories(hudor_test_calibrate PRIVATE ${PROJECT_SOURCE_DIR}/tests/retarget)
    add_dependencies(hudor_test_calibrate hudor-calibrate)
  endif()
  # hudor-record-demo records from a publisher in the test; hudor-retarget reads what it wrote (tests/ros).
  if(TARGET hudor-record-demo AND TARGET hudor-retarget AND TARGET hudor_test_ros_fake_robot)
    find_package(Catch2 2.13 REQUIRED)
    include(Catch)
    hudor_add_test(hudor_ros_record_demo_tests SOURCES ${PROJECT_SOURCE_DIR}/tests/ros/test_record_demo.cpp LIBS hudor::ros
      DEFINITIONS HUDOR_ROSMASTER="${HUDOR_ROSMASTER}" HUDOR_FAKE_ROBOT="$<TARGET_FILE:hudor_test_ros_fake_robot>"
                  HUDOR_RECORD_DEMO_EXE="$<TARGET_FILE:hudor-record-demo>" HUDOR_RETARGET_EXE="$<TARGET_FILE:hudor-retarget>")
    target_include_directories(hudor_ros_record_demo_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/ros)
    add_dependencies(hudor_ros_record_demo_tests hudor-record-demo hudor-retarget)
  endif()
  if(TARGET hudor-train AND TARGET hudor-eval AND TARGET hudor-make-demo AND TARGET hudor-replay)
    find_package(Catch2 2.13 REQUIRED)
    include(Catch)
    find_package(nlohmann_json 3 REQUIRED)
    # One simulated paper-sliding demonstration for the reliability and kill tests (a ctest fixture:
    # made once per ctest run, before them; they only read it).
    set(demo ${PROJECT_BINARY_DIR}/test_fixtures/paper_sliding_demo)
    add_test(NAME hudor_fixture_demo COMMAND hudor-make-demo --task paper_sliding --seed 0 --force --out ${demo})
    set_tests_properties(hudor_fixture_demo PROPERTIES FIXTURES_SETUP hudor_demo)
    set(exes HUDOR_TRAIN_EXE="$<TARGET_FILE:hudor-train>" HUDOR_EVAL_EXE="$<TARGET_FILE:hudor-eval>"
             HUDOR_MAKE_DEMO_EXE="$<TARGET_FILE:hudor-make-demo>" HUDOR_REPLAY_EXE="$<TARGET_FILE:hudor-replay>" HUDOR_FIXTURE_DEMO="${demo}")
    hudor_add_test(hudor_test_kill SOURCES ${PROJECT_SOURCE_DIR}/tests/apps/test_kill.cpp LIBS nlohmann_json::nlohmann_json
      DEFINITIONS ${exes} PROPERTIES FIXTURES_REQUIRED hudor_demo TIMEOUT 900)
    add_dependencies(hudor_test_kill hudor-train)
    # hudor-train --mpi under mpirun on loopback (issue 27): 3 ranks are the run of --envs 2, an actor
    # killed mid-run, a resumed learner, refusals. Without mpirun beside hudor::mpi the test fails, saying why.
    if(TARGET hudor::mpi)
      find_program(HUDOR_MPIRUN NAMES mpirun mpiexec)
      if(HUDOR_MPIRUN)
        hudor_add_test(hudor_test_mpi SOURCES ${PROJECT_SOURCE_DIR}/tests/apps/test_mpi.cpp
          DEFINITIONS ${exes} HUDOR_MPIRUN="${HUDOR_MPIRUN}" PROPERTIES FIXTURES_REQUIRED hudor_demo TIMEOUT 900)
        add_dependencies(hudor_test_mpi hudor-train)
      else()
        add_test(NAME hudor_test_mpi.mpirun_missing
                 COMMAND ${CMAKE_COMMAND} "-DREASON=hudor::mpi is built but mpirun is missing: install openmpi-bin (scripts/deps.sh)"
                         -P ${PROJECT_SOURCE_DIR}/tests/stages/fail.cmake)
      endif()
    endif()
    # hudor-bc-train and hudor-eval's BC methods on a tiny budget.
    if(TARGET hudor-bc-train)
      hudor_add_test(hudor_test_bc SOURCES ${PROJECT_SOURCE_DIR}/tests/apps/test_bc.cpp LIBS nlohmann_json::nlohmann_json
        DEFINITIONS ${exes} HUDOR_BC_TRAIN_EXE="$<TARGET_FILE:hudor-bc-train>" PROPERTIES FIXTURES_REQUIRED hudor_demo)
      add_dependencies(hudor_test_bc hudor-bc-train hudor-eval)
    endif()
    # The reliability tests run every app: around a user's files, with odd paths, full disks, a
    # second writer, bad numbers and bad files (issues 14 and 26).
    set(more_apps hudor-codegen hudor-retarget hudor-track hudor-reward hudor-gap)
    set(all_apps_built ON)
    foreach(app ${more_apps})
      if(NOT TARGET ${app})
        set(all_apps_built OFF)
      endif()
    endforeach()
    if(all_apps_built)
      list(APPEND exes HUDOR_CODEGEN_EXE="$<TARGET_FILE:hudor-codegen>" HUDOR_RETARGET_EXE="$<TARGET_FILE:hudor-retarget>"
                       HUDOR_TRACK_EXE="$<TARGET_FILE:hudor-track>" HUDOR_REWARD_EXE="$<TARGET_FILE:hudor-reward>" HUDOR_GAP_EXE="$<TARGET_FILE:hudor-gap>")
      foreach(test reliability outputs)
        hudor_add_test(hudor_test_${test} SOURCES ${PROJECT_SOURCE_DIR}/tests/apps/test_${test}.cpp LIBS nlohmann_json::nlohmann_json hudor::vision
          DEFINITIONS ${exes} PROPERTIES FIXTURES_REQUIRED hudor_demo)
        add_dependencies(hudor_test_${test} hudor-train hudor-eval hudor-make-demo hudor-replay ${more_apps})
      endforeach()
    endif()
  endif()
  # hudor-gap's and hudor-eval's mains built for the JACO2 with its three-finger gripper (3 tips where
  # the human has 4; HUDOR_APP_ROBOT in the mains): a human-size/robot-size mix-up in them fails to
  # compile, and the gripper's hudor-eval replays the fixture's demonstration.
  if(TARGET hudor-gap AND TARGET hudor-eval AND EXISTS ${PROJECT_SOURCE_DIR}/include/hudor/robots/kinova_j2n6s300_gripper.hpp)
    foreach(app hudor_gap hudor_eval)
      string(REPLACE "_" "-" target ${app})
      add_executable(${app}_gripper ${PROJECT_SOURCE_DIR}/examples/${app}/main.cpp)
      get_target_property(libs ${target} LINK_LIBRARIES)
      get_target_property(defs ${target} COMPILE_DEFINITIONS)
      target_link_libraries(${app}_gripper PRIVATE ${libs})
      target_compile_definitions(${app}_gripper PRIVATE ${defs} HUDOR_APP_ROBOT=hudor::robots::KinovaJ2n6s300Gripper
                                 HUDOR_APP_ROBOT_HEADER="hudor/robots/kinova_j2n6s300_gripper.hpp")
    endforeach()
    add_test(NAME apps.hudor_eval_gripper_replays
             COMMAND hudor_eval_gripper --demo ${PROJECT_BINARY_DIR}/test_fixtures/paper_sliding_demo --methods replay --configs 1 --json
                     --robot ${PROJECT_SOURCE_DIR}/robots/kinova_j2n6s300_gripper.urdf)
    set_tests_properties(apps.hudor_eval_gripper_replays PROPERTIES FIXTURES_REQUIRED hudor_demo PASS_REGULAR_EXPRESSION "\"method\": *\"replay\"")
  endif()
  # The real-robot workflow through the apps against hudor-sim-robot on a ROS master on loopback
  # (tests/ros/test_workflow.cpp), on the hudor_demo fixture's demonstration. The simulator runs in
  # real time beside the apps: two processors each, so that nothing else loads the machine meanwhile.
  if(TARGET hudor-sim-robot AND TARGET hudor-train AND TARGET hudor-eval AND TARGET hudor-make-demo AND TARGET hudor-replay
     AND TARGET hudor-calibrate AND TARGET hudor-record-demo AND TARGET hudor-retarget AND TARGET hudor_test_ros_fake_robot)
    find_package(Catch2 2.13 REQUIRED)
    include(Catch)
    find_package(nlohmann_json 3 REQUIRED)
    hudor_add_test(hudor_ros_workflow_tests SOURCES ${PROJECT_SOURCE_DIR}/tests/ros/test_workflow.cpp
      LIBS hudor::ros nlohmann_json::nlohmann_json
      DEFINITIONS HUDOR_ROSMASTER="${HUDOR_ROSMASTER}" HUDOR_FAKE_ROBOT="$<TARGET_FILE:hudor_test_ros_fake_robot>"
                  HUDOR_SIM_ROBOT_EXE="$<TARGET_FILE:hudor-sim-robot>" HUDOR_TRAIN_EXE="$<TARGET_FILE:hudor-train>"
                  HUDOR_EVAL_EXE="$<TARGET_FILE:hudor-eval>" HUDOR_FIXTURE_DEMO="${PROJECT_BINARY_DIR}/test_fixtures/paper_sliding_demo"
                  HUDOR_CALIBRATE_EXE="$<TARGET_FILE:hudor-calibrate>" HUDOR_RECORD_DEMO_EXE="$<TARGET_FILE:hudor-record-demo>"
                  HUDOR_RETARGET_EXE="$<TARGET_FILE:hudor-retarget>"
      PROPERTIES FIXTURES_REQUIRED hudor_demo TIMEOUT 600 PROCESSORS 2)
    target_include_directories(hudor_ros_workflow_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/ros ${PROJECT_SOURCE_DIR}/tests/apps)
    add_dependencies(hudor_ros_workflow_tests hudor-sim-robot hudor-train hudor-eval hudor-make-demo hudor-calibrate hudor-record-demo hudor-retarget
                     hudor_test_ros_fake_robot)
  endif()
endfunction()
find_package(nlohmann_json 3 QUIET)
if(nlohmann_json_FOUND)
  cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL hudor_add_app_tests)
endif()
