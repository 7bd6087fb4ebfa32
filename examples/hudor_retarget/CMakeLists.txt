# hudor-retarget: a recorded demonstration -> the JACO + Allegro joint trajectory (CSV).
find_package(nlohmann_json 3 QUIET)
if(nlohmann_json_FOUND AND EXISTS ${PROJECT_SOURCE_DIR}/include/hudor/robots/jaco_allegro.hpp)
  hudor_add_app(hudor-retarget SOURCES main.cpp LIBS nlohmann_json::nlohmann_json)
endif()
