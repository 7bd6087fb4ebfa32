# hudor-bench-kinematics: generated JACO+Allegro kinematics side by side with orocos-kdl.
if(NOT EXISTS ${PROJECT_SOURCE_DIR}/include/hudor/robots/jaco_allegro.hpp)
  return()
endif()
if(TARGET hudor_kdl_reference)  # HUDOR_HAVE_KDL is not set here when tests/ found KDL first
  hudor_add_bench(hudor-bench-kinematics SOURCES kinematics_bench.cpp LIBS hudor_kdl_reference)
  target_compile_definitions(hudor-bench-kinematics PRIVATE HUDOR_BENCH_WITH_KDL=1)
else()
  hudor_add_bench(hudor-bench-kinematics SOURCES kinematics_bench.cpp)
endif()
