# hudor::collision (FCL): distances between placed primitives and self-collision of robot models.
if(TARGET hudor::collision)
  hudor_add_test(test_collision SOURCES test_shape_distance.cpp test_self_collision.cpp LIBS hudor::collision)
endif()
