# hudor-codegen: URDF -> compile-time kinematics header (see codegen/README.md).
find_package(tinyxml2 QUIET CONFIG)
find_package(urdfdom QUIET)
if(NOT tinyxml2_FOUND OR NOT urdfdom_FOUND)
  message(STATUS "hudor: hudor-codegen disabled (needs tinyxml2 and urdfdom)")
  return()
endif()

# The URDF reader and the generator, shared by the tool and its tests (tests/codegen, the parser fuzz test).
add_library(hudor_codegen_core STATIC urdf_model.cpp generator.cpp)
target_include_directories(hudor_codegen_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(hudor_codegen_core SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS})
target_link_libraries(hudor_codegen_core PUBLIC hudor::hudor PRIVATE hudor_warnings tinyxml2::tinyxml2 ${urdfdom_LIBRARIES})
add_executable(hudor-codegen main.cpp)
add_executable(hudor::hudor-codegen ALIAS hudor-codegen)
target_link_libraries(hudor-codegen PRIVATE hudor_codegen_core hudor_warnings)
install(TARGETS hudor-codegen EXPORT hudorTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The project's robots: hudor-regenerate-robots rewrites the checked-in headers in include/hudor/robots
# from robots/*.urdf; the golden-file tests (tests/codegen) regenerate them into the build tree.
include(${CMAKE_CURRENT_SOURCE_DIR}/robots.cmake)
set(regenerate_commands)
foreach(robot IN LISTS HUDOR_ROBOTS)
  if(EXISTS ${PROJECT_SOURCE_DIR}/robots/${robot}.urdf)
    list(APPEND regenerate_commands COMMAND hudor-codegen --urdf ${PROJECT_SOURCE_DIR}/robots/${robot}.urdf
         --tips ${HUDOR_ROBOT_${robot}_TIPS} --name ${HUDOR_ROBOT_${robot}_CLASS} --namespace hudor::robots
         --out ${PROJECT_SOURCE_DIR}/include/hudor/robots/${robot}.hpp)
  endif()
endforeach()
if(regenerate_commands)
  add_custom_target(hudor-regenerate-robots ${regenerate_commands}
    COMMENT "hudor-codegen: regenerating include/hudor/robots/*.hpp from robots/*.urdf" VERBATIM)
endif()
