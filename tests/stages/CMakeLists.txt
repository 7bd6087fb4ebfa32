# The stages (README.md, "The pipeline, and where each stage lives"): no header includes a later
# stage (scripts/check_stages.py, also on trees with a bad include, where it must fail).
find_package(Python3 COMPONENTS Interpreter)
if(NOT Python3_Interpreter_FOUND)
  message(STATUS "hudor: no Python 3: the stage check is off")
  return()
endif()
set(check_stages ${PROJECT_SOURCE_DIR}/scripts/check_stages.py)

add_test(NAME stages.no_header_includes_a_later_stage
         COMMAND ${Python3_EXECUTABLE} ${check_stages} ${PROJECT_SOURCE_DIR})
add_test(NAME stages.the_check_fails_on_a_later_stage_include
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_check_stages.py ${check_stages} ${PROJECT_SOURCE_DIR})
