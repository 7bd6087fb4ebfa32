# hudor::collision on the generated JACO + Allegro: distances, gradients, IK constraint rows.
if(TARGET hudor::collision AND EXISTS ${PROJECT_SOURCE_DIR}/include/hudor/robots/jaco_allegro.hpp)
  hudor_add_bench(hudor-bench-collision SOURCES bench_collision.cpp LIBS hudor::collision)
endif()
