# The stages (README.md, "The pipeline, and where each stage lives"): no header includes a later
# stage (scripts/check_stages.py, also on a tree with a bad include, where it must fail), and every
# public header compiles alone, with the warnings of the project's own targets, linked with the
# component target it needs (check_stages.py --targets): an object library per set of targets,
# built by default. Headers whose target is not built here (no ROS, no MuJoCo) are left out.
# Without Python the stage check cannot run: its test is there and fails, saying why (a tree whose
# stages are unchecked must not pass).
find_package(Python3 COMPONENTS Interpreter)
if(NOT Python3_Interpreter_FOUND)
  message(WARNING "hudor: no Python 3: the stage check fails (install python3) and the headers-alone check is off")
  add_test(NAME stages.no_header_includes_a_later_stage
           COMMAND ${CMAKE_COMMAND} "-DREASON=the stage check (scripts/check_stages.py) needs Python 3, which CMake did not find"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/fail.cmake)
  return()
endif()
set(check_stages ${PROJECT_SOURCE_DIR}/scripts/check_stages.py)

add_test(NAME stages.no_header_includes_a_later_stage
         COMMAND ${Python3_EXECUTABLE} ${check_stages} ${PROJECT_SOURCE_DIR})
add_test(NAME stages.the_check_fails_on_a_later_stage_include
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_check_stages.py ${check_stages} ${PROJECT_SOURCE_DIR})

add_test(NAME stages.only_the_learning_apps_include_experiment
         COMMAND ${CMAKE_COMMAND} -DEXAMPLES=${PROJECT_SOURCE_DIR}/examples -P ${CMAKE_CURRENT_SOURCE_DIR}/learning_apps.cmake)

if(NOT nlohmann_json_FOUND)
  message(STATUS "hudor: no nlohmann-json: the headers-alone check is off (the file readers need it)")
  return()
endif()
# The targets each header needs follow its includes: configure again when a header, the README's
# table or the script changes.
file(GLOB_RECURSE public_headers CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/include/hudor/*.hpp ${PROJECT_SOURCE_DIR}/include/hudor/*.h)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${public_headers} ${check_stages} ${PROJECT_SOURCE_DIR}/README.md)
execute_process(COMMAND ${Python3_EXECUTABLE} ${check_stages} --targets ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE header_targets RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "hudor: ${check_stages} --targets failed (${rc})")
endif()
string(REPLACE "\n" ";" header_targets "${header_targets}")
set(groups "")
set(skipped 0)
foreach(entry IN LISTS header_targets)
  if(entry STREQUAL "")
    continue()
  endif()
  string(REPLACE "=" ";" entry "${entry}")
  list(GET entry 0 header)
  list(GET entry 1 group)
  string(REPLACE "+" ";" targets "${group}")
  set(available TRUE)
  foreach(t IN LISTS targets)
    if(NOT (t STREQUAL "hudor" OR TARGET hudor_${t}))
      set(available FALSE)
    endif()
  endforeach()
  if(NOT available)
    math(EXPR skipped "${skipped} + 1")
    continue()
  endif()
  string(REPLACE "/" "__" name "${header}")
  string(REGEX REPLACE "\\.[a-z]+$" ".cpp" name "${name}")
  set(source ${CMAKE_CURRENT_BINARY_DIR}/alone/${name})
  file(CONFIGURE OUTPUT ${source} CONTENT "#include \"${header}\"\n" @ONLY)
  string(REPLACE "+" "_" group_name "${group}")
  if(NOT group_name IN_LIST groups)
    list(APPEND groups ${group_name})
    set(libs_${group_name} "")
    foreach(t IN LISTS targets)
      if(t STREQUAL "hudor")
        list(APPEND libs_${group_name} hudor)
      else()
        list(APPEND libs_${group_name} hudor_${t})
      endif()
    endforeach()
  endif()
  list(APPEND sources_${group_name} ${source})
endforeach()
foreach(group IN LISTS groups)
  add_library(hudor_headers_alone_${group} OBJECT ${sources_${group}})
  target_link_libraries(hudor_headers_alone_${group} PRIVATE ${libs_${group}} hudor_warnings)
  # Nothing is emitted from a file that only includes a header: optimising it would only cost time.
  target_compile_options(hudor_headers_alone_${group} PRIVATE -O0)
endforeach()
message(STATUS "hudor: headers compiled alone: every public header but ${skipped} whose component is not built (${groups})")
