# The MuJoCo scenes (tests/CMakeLists.txt: HUDOR_SCENE_TESTS): the environment, and the tasks'
# scenes.
if(HUDOR_SCENE_TESTS)
  hudor_add_test(hudor_sim_tests SOURCES test_mujoco_env.cpp LIBS ${hudor_scene_libs})
  hudor_add_test(hudor_sim_task_tests SOURCES test_tasks.cpp LIBS ${hudor_scene_libs})
endif()
