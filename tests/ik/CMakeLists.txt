hudor_add_test(hudor_test_ik SOURCES test_ik_solvers.cpp test_trajectory_retarget.cpp)

# The generated robot models (hudor-codegen's committed headers).
if(EXISTS ${PROJECT_SOURCE_DIR}/include/hudor/robots/jaco_allegro.hpp
   AND EXISTS ${PROJECT_SOURCE_DIR}/include/hudor/robots/kinova_j2n6s300.hpp)
  hudor_add_test(hudor_test_ik_robots SOURCES test_ik_generated_models.cpp)
endif()

# Collision-aware IK: FCL through hudor::collision.
if(TARGET hudor::collision AND EXISTS ${PROJECT_SOURCE_DIR}/include/hudor/robots/jaco_allegro.hpp
   AND EXISTS ${PROJECT_SOURCE_DIR}/include/hudor/collision/self_collision.hpp)
  hudor_add_test(hudor_test_ik_collision SOURCES test_ik_collision.cpp LIBS hudor::collision)
endif()
