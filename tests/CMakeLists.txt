find_package(Catch2 2.13 REQUIRED)
include(Catch)
include(${PROJECT_SOURCE_DIR}/cmake/HudorKdl.cmake)

# hudor_add_test(<name> SOURCES <files> [LIBS <targets>] [DEFINITIONS <defs>] [PROPERTIES <ctest properties>])
# One Catch2 executable; every TEST_CASE becomes a ctest. A test that prints HUDOR_SKIPPED
# (see support/hudor_test_support.hpp) is reported as skipped, e.g. when ../shared is absent.
function(hudor_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;DEFINITIONS;PROPERTIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE hudor::hudor hudor_warnings Catch2::Catch2WithMain ${ARG_LIBS})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(${name} PRIVATE
    HUDOR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    HUDOR_BINARY_DIR="${PROJECT_BINARY_DIR}"
    HUDOR_SHARED_DIR_DEFAULT="${PROJECT_SOURCE_DIR}/../shared"
    ${ARG_DEFINITIONS})
  catch_discover_tests(${name} PROPERTIES SKIP_REGULAR_EXPRESSION "HUDOR_SKIPPED" ${ARG_PROPERTIES})
endfunction()

# The tests in the MuJoCo scenes need MuJoCo, OpenCV (marker texture, colour masks, ArUco), OSMesa
# (offscreen rendering), nlohmann-json and the generated JACO + Allegro model: HUDOR_SCENE_TESTS
# says whether all are there, and hudor_scene_libs holds what such a test links.
find_package(nlohmann_json 3 QUIET)
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(OSMESA QUIET IMPORTED_TARGET osmesa)
endif()
set(HUDOR_SCENE_TESTS OFF)
if(TARGET hudor::mujoco AND TARGET hudor::vision AND OSMESA_FOUND AND nlohmann_json_FOUND
   AND EXISTS ${PROJECT_SOURCE_DIR}/include/hudor/robots/jaco_allegro.hpp)
  set(HUDOR_SCENE_TESTS ON)
  set(hudor_scene_libs hudor::mujoco hudor::vision PkgConfig::OSMESA nlohmann_json::nlohmann_json)
endif()

foreach(module stages core kinematics codegen robots retarget ik collision tracking reward policy bc env sim ros pipeline experiment fuzz apps install python)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
