# Demonstration format, calibration and alignment (Eigen + nlohmann-json), and the ArUco
# calibration solver (hudor::vision).
find_package(nlohmann_json 3 QUIET)
if(NOT nlohmann_json_FOUND)
  message(STATUS "tests/retarget: nlohmann_json not found, demonstration and calibration tests skipped")
  return()
endif()

hudor_add_test(test_retarget_data
  SOURCES test_demonstration.cpp test_calibration.cpp test_alignment.cpp
  LIBS nlohmann_json::nlohmann_json)

if(TARGET hudor::vision)
  hudor_add_test(test_vision_calibration
    SOURCES test_vision_calibration.cpp test_calibration_capture.cpp
    LIBS hudor::vision nlohmann_json::nlohmann_json)
endif()
