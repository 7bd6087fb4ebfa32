# orocos-kdl and kdl_parser, the reference kinematics of the tests and benchmarks.
# kdl_parser's CMake config drags in catkin/ament Python, so it is found as a plain library.
if(TARGET hudor_kdl_reference)
  set(HUDOR_HAVE_KDL TRUE)
  return()
endif()
find_package(orocos_kdl QUIET)
find_library(HUDOR_KDL_PARSER_LIBRARY NAMES kdl_parser)
find_path(HUDOR_KDL_PARSER_INCLUDE_DIR kdl_parser/kdl_parser.hpp)
find_package(urdfdom QUIET)
if(orocos_kdl_FOUND AND HUDOR_KDL_PARSER_LIBRARY AND HUDOR_KDL_PARSER_INCLUDE_DIR AND urdfdom_FOUND)
  add_library(hudor_kdl_reference INTERFACE)
  target_include_directories(hudor_kdl_reference SYSTEM INTERFACE
    ${orocos_kdl_INCLUDE_DIRS} ${HUDOR_KDL_PARSER_INCLUDE_DIR} ${urdfdom_INCLUDE_DIRS})
  target_link_libraries(hudor_kdl_reference INTERFACE
    ${HUDOR_KDL_PARSER_LIBRARY} ${orocos_kdl_LIBRARIES} ${urdfdom_LIBRARIES})
  set(HUDOR_HAVE_KDL TRUE)
else()
  set(HUDOR_HAVE_KDL FALSE)
endif()
message(STATUS "hudor: orocos-kdl reference ${HUDOR_HAVE_KDL}")
