# The MuJoCo scenes: need MuJoCo, OpenCV (marker texture, colour masks, ArUco), OSMesa (offscreen
# rendering) and the generated JACO + Allegro model.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(OSMESA QUIET IMPORTED_TARGET osmesa)
endif()
if(TARGET hudor::mujoco AND TARGET hudor::vision AND OSMESA_FOUND
   AND EXISTS ${PROJECT_SOURCE_DIR}/include/hudor/robots/jaco_allegro.hpp)
  hudor_add_test(hudor_sim_tests SOURCES test_mujoco_env.cpp LIBS hudor::mujoco hudor::vision PkgConfig::OSMESA)
  find_package(nlohmann_json 3 QUIET)
  if(nlohmann_json_FOUND)
    hudor_add_test(hudor_sim_task_tests SOURCES test_tasks.cpp LIBS hudor::mujoco hudor::vision PkgConfig::OSMESA nlohmann_json::nlohmann_json)
  endif()
endif()
