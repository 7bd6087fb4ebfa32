hudor_add_test(hudor_test_ik SOURCES test_ik_solvers.cpp test_trajectory_retarget.cpp)

# The generated robot models (hudor-codegen's committed headers).
if(EXISTS ${PROJECT_SOURCE_DIR}/include/hudor/robots/jaco_allegro.hpp
   AND EXISTS ${PROJECT_SOURCE_DIR}/include/hudor/robots/kinova_j2n6s300.hpp)
  hudor_add_test(hudor_test_ik_robots SOURCES test_ik_generated_models.cpp)
  # The demonstration pipeline and the CLI (skipped when examples/hudor-retarget is not built).
  find_package(nlohmann_json 3 QUIET)
  if(nlohmann_json_FOUND)
    hudor_add_test(hudor_test_ik_demonstration SOURCES test_ik_demonstration.cpp LIBS nlohmann_json::nlohmann_json)
  endif()
endif()

# Collision-aware IK: FCL through hudor::collision.
if(TARGET hudor::collision AND EXISTS ${PROJECT_SOURCE_DIR}/include/hudor/robots/jaco_allegro.hpp
   AND EXISTS ${PROJECT_SOURCE_DIR}/include/hudor/collision/self_collision.hpp)
  hudor_add_test(hudor_test_ik_collision SOURCES test_ik_collision.cpp test_table_clearance_ik.cpp LIBS hudor::collision)
endif()
