# The Python package hudor: its compiled part hudor._hudor (pybind11) and the Python files around
# it, assembled in ${HUDOR_PYTHON_OUTPUT_DIR} (build/python/hudor: PYTHONPATH=build/python imports
# it from the build tree; the tests do). `pip install .` (setup.py) builds the same target.
if(NOT hudor_python_available OR NOT TARGET hudor_vision OR NOT nlohmann_json_FOUND
   OR NOT EXISTS ${PROJECT_SOURCE_DIR}/include/hudor/robots/jaco_allegro.hpp)
  message(STATUS "hudor: the Python module is off (it needs python3-dev, pybind11-dev, FCL, OpenCV and nlohmann-json)")
  return()
endif()

set(HUDOR_PYTHON_OUTPUT_DIR ${PROJECT_BINARY_DIR}/python/hudor CACHE PATH "Where the hudor package is assembled")
file(GLOB hudor_python_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# hudor.env (the task session, env.cpp) needs the simulator: without MuJoCo the module has no env.
list(FILTER hudor_python_sources EXCLUDE REGEX "/env\\.cpp$")
# NO_EXTRAS: no link-time optimisation (a much longer link for no measured gain here); the module's
# symbols are hidden all the same.
pybind11_add_module(hudor_python_module MODULE NO_EXTRAS ${hudor_python_sources})
set_target_properties(hudor_python_module PROPERTIES OUTPUT_NAME _hudor LIBRARY_OUTPUT_DIRECTORY ${HUDOR_PYTHON_OUTPUT_DIR})
target_link_libraries(hudor_python_module PRIVATE hudor_python hudor_vision hudor_collision nlohmann_json::nlohmann_json hudor_warnings)
if(hudor_mujoco_available)
  # hudor.env (env.cpp) apart, with the simulator's flags: the other sources do not see them.
  add_library(hudor_python_env OBJECT src/env.cpp)
  set_target_properties(hudor_python_env PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON POSITION_INDEPENDENT_CODE ON)
  target_link_libraries(hudor_python_env PRIVATE pybind11::module hudor_python hudor_mujoco hudor_vision nlohmann_json::nlohmann_json hudor_warnings)
  target_link_libraries(hudor_python_module PRIVATE hudor_python_env)
  set_source_files_properties(src/module.cpp PROPERTIES COMPILE_DEFINITIONS HUDOR_PYTHON_WITH_SIM)
endif()

file(GLOB hudor_python_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/hudor/*.py)
set(copied "")
foreach(file IN LISTS hudor_python_files)
  get_filename_component(name ${file} NAME)
  add_custom_command(OUTPUT ${HUDOR_PYTHON_OUTPUT_DIR}/${name}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${file} ${HUDOR_PYTHON_OUTPUT_DIR}/${name}
                     DEPENDS ${file} VERBATIM)
  list(APPEND copied ${HUDOR_PYTHON_OUTPUT_DIR}/${name})
endforeach()
# The task files and the robot's URDF the sessions read by default, in the package (hudor/data/).
file(GLOB hudor_task_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tasks/*.json)
foreach(file IN LISTS hudor_task_files ITEMS ${PROJECT_SOURCE_DIR}/robots/jaco_allegro.urdf)
  get_filename_component(name ${file} NAME)
  set(target_file ${HUDOR_PYTHON_OUTPUT_DIR}/data/${name})
  if(name MATCHES "\\.json$")
    set(target_file ${HUDOR_PYTHON_OUTPUT_DIR}/data/tasks/${name})
  endif()
  add_custom_command(OUTPUT ${target_file} COMMAND ${CMAKE_COMMAND} -E copy_if_different ${file} ${target_file} DEPENDS ${file} VERBATIM)
  list(APPEND copied ${target_file})
endforeach()
add_custom_target(hudor-python ALL DEPENDS ${copied} hudor_python_module)

# cmake --install build --component python: the package into HUDOR_PYTHON_INSTALL_DIR (default: the
# site-packages of the Python it was built for).
if(NOT DEFINED HUDOR_PYTHON_INSTALL_DIR)
  set(HUDOR_PYTHON_INSTALL_DIR ${Python3_SITEARCH})
endif()
install(TARGETS hudor_python_module LIBRARY DESTINATION ${HUDOR_PYTHON_INSTALL_DIR}/hudor COMPONENT python EXCLUDE_FROM_ALL)
install(FILES ${hudor_python_files} DESTINATION ${HUDOR_PYTHON_INSTALL_DIR}/hudor COMPONENT python EXCLUDE_FROM_ALL)
install(FILES ${hudor_task_files} DESTINATION ${HUDOR_PYTHON_INSTALL_DIR}/hudor/data/tasks COMPONENT python EXCLUDE_FROM_ALL)
install(FILES ${PROJECT_SOURCE_DIR}/robots/jaco_allegro.urdf DESTINATION ${HUDOR_PYTHON_INSTALL_DIR}/hudor/data COMPONENT python EXCLUDE_FROM_ALL)
