# hudor-calibrate: the calibration chain from camera frames of the ArUco markers (needs hudor::vision).
if(TARGET hudor::vision AND nlohmann_json_FOUND AND EXISTS ${PROJECT_SOURCE_DIR}/include/hudor/robots/jaco_allegro.hpp)
  hudor_add_app(hudor-calibrate SOURCES main.cpp LIBS hudor::vision nlohmann_json::nlohmann_json)
endif()
