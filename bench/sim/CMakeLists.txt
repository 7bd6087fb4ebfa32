# hudor-bench-sim: a physics step of each task's full scene and a rendered 480 x 480 frame.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(OSMESA QUIET IMPORTED_TARGET osmesa)
endif()
find_package(nlohmann_json 3 QUIET)
if(TARGET hudor::mujoco AND TARGET hudor::vision AND OSMESA_FOUND AND nlohmann_json_FOUND
   AND EXISTS ${PROJECT_SOURCE_DIR}/include/hudor/robots/jaco_allegro.hpp)
  hudor_add_bench(hudor-bench-sim SOURCES bench_sim.cpp LIBS hudor::mujoco hudor::vision PkgConfig::OSMESA nlohmann_json::nlohmann_json)
  target_compile_definitions(hudor-bench-sim PRIVATE HUDOR_BENCH_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/bench_scratch")
endif()
