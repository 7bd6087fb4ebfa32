# The experiment stage's run files: training logs, their re-reading for plots, run.json, the start sets
# (OpenCV through the pipeline's trainer, nlohmann-json).
if(TARGET hudor::vision AND nlohmann_json_FOUND)
  hudor_add_test(hudor_experiment_tests SOURCES test_run_files.cpp test_start_sets.cpp LIBS hudor::vision nlohmann_json::nlohmann_json)
endif()

# The experiment stage on the simulated tasks (the human demonstrations, the replay, the gap grid).
if(HUDOR_SCENE_TESTS)
  hudor_add_test(hudor_experiment_sim_tests SOURCES test_human_demo.cpp LIBS ${hudor_scene_libs})
  # The task outcomes the cheaper episode keeps (issue 27): a test case a task and an episode arm
  # (cheaper, reference), 45-70 s each at load 14 on the 2 cores.
  hudor_add_test(hudor_episode_outcome_tests SOURCES test_episode_outcomes.cpp LIBS ${hudor_scene_libs})
  # The behaviour-cloning data against the simulator's ground truth.
  hudor_add_test(hudor_bc_data_tests SOURCES test_bc_data.cpp LIBS ${hudor_scene_libs})
endif()

# The loop on a second robot: the JACO2 with its own three-finger gripper on paper sliding.
if(HUDOR_SCENE_TESTS)
  hudor_add_test(hudor_gripper_loop_tests SOURCES test_gripper_loop.cpp LIBS ${hudor_scene_libs})
endif()

# Training with parallel environments (issue 27): one environment is the loop it replaced, two are
# the same for a seed, also resumed at a round's end: 23 s and 42 s (3 and 12 episodes) at load 13 on the 2 cores.
if(HUDOR_SCENE_TESTS)
  hudor_add_test(hudor_parallel_envs_tests SOURCES test_parallel_envs.cpp LIBS ${hudor_scene_libs})
endif()
