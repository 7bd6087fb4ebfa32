# Installs hudor into a prefix inside the build tree, then configures, builds and runs a small
# downstream project against it with find_package(hudor CONFIG REQUIRED).
if(NOT TARGET hudor-codegen)
  return()
endif()
add_test(NAME install.downstream_project_builds_against_installed_package
  COMMAND ${CMAKE_COMMAND}
    -DHUDOR_BUILD_DIR=${PROJECT_BINARY_DIR}
    -DPREFIX=${CMAKE_CURRENT_BINARY_DIR}/prefix
    -DDOWNSTREAM_SOURCE=${CMAKE_CURRENT_SOURCE_DIR}/downstream
    -DDOWNSTREAM_BUILD=${CMAKE_CURRENT_BINARY_DIR}/downstream-build
    -DGENERATOR=${CMAKE_GENERATOR}
    -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_install_test.cmake)
set_tests_properties(install.downstream_project_builds_against_installed_package PROPERTIES
  TIMEOUT 300 RUN_SERIAL TRUE)
