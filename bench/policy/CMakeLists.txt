if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench_drqv2.cpp)
  hudor_add_bench(hudor-bench-policy SOURCES bench_drqv2.cpp)
endif()
