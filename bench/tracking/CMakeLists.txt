# Lucas-Kanade and rigid-object tracking speed on synthetic 480 x 480 frames, one core.
if(TARGET hudor::vision)
  hudor_add_bench(hudor-bench-tracking SOURCES bench_tracking.cpp LIBS hudor::vision)
  target_include_directories(hudor-bench-tracking PRIVATE ${PROJECT_SOURCE_DIR}/tests/tracking)
endif()
