# The pipeline module: the tracker adapter, the three rewards behind one interface, the training
# log and checkpoints, plots (tests/pipeline/test_pipeline.cpp, OpenCV only), the rewarder's
# allocation-free scoring (test_rewarder_allocation.cpp), and rollouts in the
# MuJoCo paper-sliding scene (test_sim_rollout.cpp).
find_package(nlohmann_json 3 QUIET)
if(TARGET hudor::vision)
  hudor_add_test(hudor_pipeline_tests SOURCES test_pipeline.cpp LIBS hudor::vision)
  hudor_add_test(hudor_pipeline_rewarder_allocation_tests SOURCES test_rewarder_allocation.cpp LIBS hudor::vision)
endif()
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(OSMESA QUIET IMPORTED_TARGET osmesa)
endif()
if(TARGET hudor::mujoco AND TARGET hudor::vision AND OSMESA_FOUND AND nlohmann_json_FOUND
   AND EXISTS ${PROJECT_SOURCE_DIR}/include/hudor/robots/jaco_allegro.hpp)
  hudor_add_test(hudor_pipeline_sim_tests SOURCES test_sim_rollout.cpp LIBS hudor::mujoco hudor::vision PkgConfig::OSMESA nlohmann_json::nlohmann_json)
endif()
