# hudor-replay: a demonstration retargeted and replayed open loop in the task's MuJoCo scene.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(OSMESA QUIET IMPORTED_TARGET osmesa)
endif()
find_package(nlohmann_json 3 QUIET)
if(TARGET hudor::mujoco AND TARGET hudor::vision AND OSMESA_FOUND AND nlohmann_json_FOUND
   AND EXISTS ${PROJECT_SOURCE_DIR}/include/hudor/robots/jaco_allegro.hpp)
  hudor_add_app(hudor-replay SOURCES main.cpp LIBS hudor::mujoco hudor::vision PkgConfig::OSMESA nlohmann_json::nlohmann_json)
endif()
