# hudor_add_app(<name> SOURCES <files> [LIBS <targets>]): an example app, installed with hudor.
function(hudor_add_app name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE hudor::hudor hudor_warnings ${ARG_LIBS})
  target_compile_definitions(${name} PRIVATE HUDOR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()

# hudor_add_sim_app(<name> SOURCES <files> [ROBOT]): an app on the MuJoCo scenes (MuJoCo, OSMesa,
# OpenCV, nlohmann-json and the generated JACO + Allegro model), defined only where all of them
# exist. ROBOT: it also runs on the robot through the ROS bridge where hudor::ros exists
# (HUDOR_WITH_ROS is 1 then, else 0).
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(OSMESA QUIET IMPORTED_TARGET GLOBAL osmesa)
endif()
find_package(nlohmann_json 3 QUIET)
function(hudor_add_sim_app name)
  cmake_parse_arguments(ARG "ROBOT" "" "SOURCES" ${ARGN})
  if(TARGET hudor::mujoco AND TARGET hudor::vision AND OSMESA_FOUND AND nlohmann_json_FOUND
     AND EXISTS ${PROJECT_SOURCE_DIR}/include/hudor/robots/jaco_allegro.hpp)
    set(ros "")
    if(ARG_ROBOT AND TARGET hudor::ros)
      set(ros hudor::ros)
    endif()
    hudor_add_app(${name} SOURCES ${ARG_SOURCES} LIBS hudor::mujoco hudor::vision PkgConfig::OSMESA nlohmann_json::nlohmann_json ${ros})
    if(ros)
      target_compile_definitions(${name} PRIVATE HUDOR_WITH_ROS=1)
    else()
      target_compile_definitions(${name} PRIVATE HUDOR_WITH_ROS=0)
    endif()
  endif()
endfunction()

file(GLOB hudor_example_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT hudor_example_dirs)
foreach(dir ${hudor_example_dirs})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
