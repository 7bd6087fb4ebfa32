hudor_add_test(hudor_test_reward SOURCES test_tracks_io.cpp test_object_rewards.cpp test_sinkhorn.cpp test_ot_features.cpp)

# The CLI is run as a user runs it; it exists only when the examples are built.
if(HUDOR_BUILD_EXAMPLES)
  hudor_add_test(hudor_test_reward_cli SOURCES test_reward_cli.cpp
    DEFINITIONS HUDOR_REWARD_CLI="$<TARGET_FILE:hudor-reward>")
  add_dependencies(hudor_test_reward_cli hudor-reward)
endif()
