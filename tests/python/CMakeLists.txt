# The Python package's pytest tests, one ctest per test function (python.<file>.<function>), run by
# the Python the module was built for (/usr/bin/python3 by default: it sees Debian's numpy, POT,
# pytest). A test that skips (e.g. without ../shared) is reported as skipped.
#   hudor-test-python-reference  the C++ results the bindings are compared with (cpp_reference.cpp)
#   hudor_test_user_robot        a user's generated model bound with HUDOR_PYTHON_ROBOT_MODULE
#   hudor_test_user_robots       bind_robot in a module of one's own, on models bound elsewhere already
# The apps the tests also compare with (hudor-retarget, hudor-reward, hudor-track) are defined in examples/,
# read after tests/: the tests are declared at the end of the top-level directory.
if(NOT HUDOR_BUILD_PYTHON OR NOT hudor_python_available OR NOT TARGET hudor_vision)
  return()
endif()
execute_process(COMMAND ${Python3_EXECUTABLE} -c "import numpy, pytest" RESULT_VARIABLE no_pytest OUTPUT_QUIET ERROR_QUIET)
if(no_pytest)
  message(STATUS "hudor: ${Python3_EXECUTABLE} lacks numpy or pytest (python3-numpy, python3-pytest): the Python tests are off")
  return()
endif()

add_executable(hudor-test-python-reference cpp_reference.cpp)
target_link_libraries(hudor-test-python-reference PRIVATE hudor::hudor hudor::collision hudor::vision hudor_warnings)

if(TARGET hudor-codegen)  # without it the tests that import the modules skip
  foreach(module hudor_test_user_robot hudor_test_user_robots)
    pybind11_add_module(${module} MODULE NO_EXTRAS user_robot/${module}.cpp)
    set_target_properties(${module} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/modules)
    target_link_libraries(${module} PRIVATE hudor_python nlohmann_json::nlohmann_json hudor_warnings)
    hudor_generate_robot(${module} URDF user_robot/planar_arm.urdf TIPS tool NAME PlanarArm NAMESPACE test
                         OUTPUT test/planar_arm.hpp)
  endforeach()
endif()

# Called at the end of the top-level directory, when the module and the apps are defined.
function(hudor_add_python_tests)
  if(NOT TARGET hudor_python_module)
    return()
  endif()
  set(here ${PROJECT_SOURCE_DIR}/tests/python)
  set(env "PYTHONPATH=${PROJECT_BINARY_DIR}/python:${PROJECT_BINARY_DIR}/tests/python/modules"
          "PYTHONDONTWRITEBYTECODE=1" "HUDOR_SOURCE_DIR=${PROJECT_SOURCE_DIR}" "HUDOR_BINARY_DIR=${PROJECT_BINARY_DIR}"
          "HUDOR_SHARED_DIR=${PROJECT_SOURCE_DIR}/../shared"
          "HUDOR_REFERENCE_EXE=$<TARGET_FILE:hudor-test-python-reference>")
  if(HUDOR_SANITIZE)
    # The modules are built with AddressSanitizer and UBSan: their runtimes must come first in the
    # Python process. Python's own allocations live to its exit: no leak report.
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so OUTPUT_VARIABLE asan OUTPUT_STRIP_TRAILING_WHITESPACE)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libubsan.so OUTPUT_VARIABLE ubsan OUTPUT_STRIP_TRAILING_WHITESPACE)
    list(APPEND env "LD_PRELOAD=${asan}:${ubsan}" "ASAN_OPTIONS=detect_leaks=0")
  endif()
  foreach(app hudor-retarget hudor-reward hudor-track hudor-eval hudor-replay hudor-make-demo hudor-train hudor-gap)
    if(TARGET ${app})
      string(TOUPPER ${app} var)
      string(REPLACE "-" "_" var ${var})
      list(APPEND env "${var}_EXE=$<TARGET_FILE:${app}>")
    endif()
  endforeach()
  file(GLOB files CONFIGURE_DEPENDS ${here}/test_*.py)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${files})  # a new test function: configure again
  foreach(file IN LISTS files)
    get_filename_component(stem ${file} NAME_WE)
    string(REGEX REPLACE "^test_" "" group ${stem})
    file(STRINGS ${file} defs REGEX "^def test_[A-Za-z0-9_]+\\(")
    foreach(def IN LISTS defs)
      string(REGEX REPLACE "^def (test_[A-Za-z0-9_]+)\\(.*" "\\1" name "${def}")
      add_test(NAME python.${group}.${name}
               COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider --rootdir=${here} ${file}::${name}
               WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
      set_tests_properties(python.${group}.${name} PROPERTIES ENVIRONMENT "${env}" SKIP_REGULAR_EXPRESSION "[0-9]+ skipped")
    endforeach()
  endforeach()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL hudor_add_python_tests)
