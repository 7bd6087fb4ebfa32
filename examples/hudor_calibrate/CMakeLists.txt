# hudor-calibrate: the calibration chain from camera frames of the ArUco markers (needs hudor::vision);
# with hudor::ros it also captures them on the robot (--live; HUDOR_WITH_ROS is 1 then, else 0).
if(TARGET hudor::vision AND nlohmann_json_FOUND AND EXISTS ${PROJECT_SOURCE_DIR}/include/hudor/robots/jaco_allegro.hpp)
  if(TARGET hudor::ros)
    hudor_add_app(hudor-calibrate SOURCES main.cpp LIBS hudor::vision hudor::ros nlohmann_json::nlohmann_json)
    target_compile_definitions(hudor-calibrate PRIVATE HUDOR_WITH_ROS=1)
  else()
    hudor_add_app(hudor-calibrate SOURCES main.cpp LIBS hudor::vision nlohmann_json::nlohmann_json)
    target_compile_definitions(hudor-calibrate PRIVATE HUDOR_WITH_ROS=0)
  endif()
endif()
