# hudor::collision (FCL): distances between placed primitives and self-collision of robot models.
if(TARGET hudor::collision)
  set(hudor_collision_tests test_shape_distance.cpp test_self_collision.cpp test_collision_allocation.cpp)
  if(EXISTS ${PROJECT_SOURCE_DIR}/include/hudor/robots/jaco_allegro.hpp)
    list(APPEND hudor_collision_tests test_jaco_allegro_collision.cpp)
  endif()
  hudor_add_test(test_collision SOURCES ${hudor_collision_tests} LIBS hudor::collision)
endif()
