cmake_minimum_required(VERSION 3.22)
project(hudor VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Header-only C++20 library: dexterous robot learning from one human video (HuDOR)")

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

option(HUDOR_BUILD_CODEGEN "Build hudor-codegen (needs urdfdom)" ON)
option(HUDOR_BUILD_TESTS "Build the Catch2 tests" ${PROJECT_IS_TOP_LEVEL})
option(HUDOR_BUILD_BENCH "Build the Google Benchmark microbenchmarks" ${PROJECT_IS_TOP_LEVEL})
option(HUDOR_BUILD_EXAMPLES "Build the example apps" ${PROJECT_IS_TOP_LEVEL})
option(HUDOR_WERROR "Treat warnings as errors in the project's own targets" OFF)
option(HUDOR_SANITIZE "Build tests with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# The core library: header-only, Eigen alone.
add_library(hudor INTERFACE)
add_library(hudor::hudor ALIAS hudor)
target_include_directories(hudor INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(hudor INTERFACE cxx_std_20)
target_link_libraries(hudor INTERFACE Eigen3::Eigen)
# JSON files (calibrations, demonstrations, tasks, sessions) are read with nlohmann-json, header-only.
# Only the headers that read those files include it: a user of the rewards alone needs Eigen alone.
find_package(nlohmann_json 3 QUIET)
if(nlohmann_json_FOUND)
  target_link_libraries(hudor INTERFACE nlohmann_json::nlohmann_json)
endif()
set(hudor_export_targets hudor)

# Components with heavy dependencies: created only when their package is found.
find_package(fcl QUIET)
if(fcl_FOUND)
  add_library(hudor_collision INTERFACE)
  add_library(hudor::collision ALIAS hudor_collision)
  set_target_properties(hudor_collision PROPERTIES EXPORT_NAME collision)
  target_link_libraries(hudor_collision INTERFACE hudor fcl)
  list(APPEND hudor_export_targets hudor_collision)
endif()

find_package(OpenCV QUIET COMPONENTS core imgproc imgcodecs videoio video calib3d aruco)
if(OpenCV_FOUND)
  add_library(hudor_vision INTERFACE)
  add_library(hudor::vision ALIAS hudor_vision)
  set_target_properties(hudor_vision PROPERTIES EXPORT_NAME vision)
  target_link_libraries(hudor_vision INTERFACE hudor
    opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio opencv_video opencv_calib3d opencv_aruco)
  list(APPEND hudor_export_targets hudor_vision)
endif()

# The simulator renders offscreen through OSMesa and textures its ArUco marker with OpenCV.
find_package(mujoco QUIET)
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(OSMESA QUIET IMPORTED_TARGET osmesa)
endif()
if(mujoco_FOUND AND OSMESA_FOUND AND TARGET hudor_vision AND TARGET hudor_collision)
  add_library(hudor_mujoco INTERFACE)
  add_library(hudor::mujoco ALIAS hudor_mujoco)
  set_target_properties(hudor_mujoco PROPERTIES EXPORT_NAME mujoco)
  target_link_libraries(hudor_mujoco INTERFACE hudor hudor_vision hudor_collision mujoco::mujoco PkgConfig::OSMESA)
  list(APPEND hudor_export_targets hudor_mujoco)
  set(hudor_mujoco_available TRUE)
else()
  set(hudor_mujoco_available FALSE)
endif()

message(STATUS "hudor components: json=${nlohmann_json_FOUND} collision=${fcl_FOUND} vision=${OpenCV_FOUND} mujoco=${hudor_mujoco_available}")

# Warning flags for the project's own executables (never pushed onto users).
add_library(hudor_warnings INTERFACE)
target_compile_options(hudor_warnings INTERFACE -Wall -Wextra -Wpedantic $<$<BOOL:${HUDOR_WERROR}>:-Werror>)
if(HUDOR_SANITIZE)
  target_compile_options(hudor_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                         -fno-sanitize-recover=undefined)
  target_link_options(hudor_warnings INTERFACE -fsanitize=address,undefined)
endif()

include(cmake/HudorGenerateRobot.cmake)

if(HUDOR_BUILD_CODEGEN AND EXISTS ${PROJECT_SOURCE_DIR}/codegen/CMakeLists.txt)
  add_subdirectory(codegen)
endif()
if(HUDOR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HUDOR_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(HUDOR_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()

# Install: headers, the URDFs, the codegen tool and a relocatable package config.
install(DIRECTORY include/hudor DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY robots/ DESTINATION ${CMAKE_INSTALL_DATADIR}/hudor/robots FILES_MATCHING PATTERN "*.urdf" PATTERN "*.md")
install(TARGETS ${hudor_export_targets} EXPORT hudorTargets)
install(EXPORT hudorTargets NAMESPACE hudor:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hudor)
install(FILES cmake/HudorGenerateRobot.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hudor)
configure_package_config_file(cmake/hudorConfig.cmake.in ${PROJECT_BINARY_DIR}/hudorConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hudor)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/hudorConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/hudorConfig.cmake ${PROJECT_BINARY_DIR}/hudorConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hudor)
