# Both run on the generated robot models (hudor-codegen's committed headers).
if(NOT EXISTS ${PROJECT_SOURCE_DIR}/include/hudor/robots/jaco_allegro.hpp
   OR NOT EXISTS ${PROJECT_SOURCE_DIR}/include/hudor/robots/kinova_j2n6s300.hpp)
  return()
endif()

hudor_add_bench(hudor-bench-ik SOURCES bench_ik.cpp)

# Not a Google Benchmark: the TRAC-IK protocol, one JSON line per solver.
hudor_add_bench(hudor-bench-ik-protocol SOURCES bench_ik_protocol.cpp)
if(TARGET hudor_kdl_reference)
  target_link_libraries(hudor-bench-ik-protocol PRIVATE hudor_kdl_reference)
  target_compile_definitions(hudor-bench-ik-protocol PRIVATE HUDOR_HAVE_KDL)
endif()
