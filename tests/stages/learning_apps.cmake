# Only the apps that train or evaluate include the experiment stage (issue 28): every other app's
# needs (the argument parser and error boundary in core/, the simulated demonstration and the
# simulator as a ROS robot in sim/) sit in earlier stages. Fails naming the app and its include.
#   cmake -DEXAMPLES=<examples folder> -P learning_apps.cmake
cmake_minimum_required(VERSION 3.20)
set(learning hudor_train hudor_eval hudor_gap hudor_replay hudor_bc_train)
file(GLOB mains ${EXAMPLES}/*/main.cpp)
set(failed "")
foreach(main IN LISTS mains)
  get_filename_component(dir ${main} DIRECTORY)
  get_filename_component(app ${dir} NAME)
  if(app IN_LIST learning)
    continue()
  endif()
  file(STRINGS ${main} lines REGEX "^[ \t]*#[ \t]*include[ \t]*[\"<]hudor/experiment/")
  foreach(line IN LISTS lines)
    string(APPEND failed "\n  ${main}: ${line}")
  endforeach()
endforeach()
if(failed)
  message(FATAL_ERROR "apps that neither train nor evaluate include experiment/:${failed}")
endif()
message(STATUS "only ${learning} include experiment/")
