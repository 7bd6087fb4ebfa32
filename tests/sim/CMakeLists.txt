# The MuJoCo scenes: need MuJoCo, OpenCV (marker texture, colour masks, ArUco), OSMesa (offscreen
# rendering) and the generated JACO + Allegro model.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(OSMESA QUIET IMPORTED_TARGET osmesa)
endif()
if(TARGET hudor::mujoco AND TARGET hudor::vision AND OSMESA_FOUND
   AND EXISTS ${PROJECT_SOURCE_DIR}/include/hudor/robots/jaco_allegro.hpp)
  hudor_add_test(hudor_sim_tests SOURCES test_mujoco_env.cpp LIBS hudor::mujoco hudor::vision PkgConfig::OSMESA)
endif()
