# The pipeline module: the tracker adapter, the three rewards behind one interface, the training
# log and checkpoints, plots (tests/pipeline/test_pipeline.cpp, OpenCV only), the rewarder's
# allocation-free scoring (test_rewarder_allocation.cpp), and rollouts in the
# MuJoCo paper-sliding scene (test_sim_rollout.cpp).
if(TARGET hudor::vision)
  hudor_add_test(hudor_pipeline_tests SOURCES test_pipeline.cpp LIBS hudor::vision)
  hudor_add_test(hudor_pipeline_rewarder_allocation_tests SOURCES test_rewarder_allocation.cpp LIBS hudor::vision)
endif()
if(HUDOR_SCENE_TESTS)
  hudor_add_test(hudor_pipeline_sim_tests SOURCES test_sim_rollout.cpp LIBS ${hudor_scene_libs})
endif()
