find_package(nlohmann_json 3 QUIET)
if(nlohmann_json_FOUND)
  hudor_add_test(hudor_env_tests SOURCES test_safety.cpp test_replay.cpp LIBS nlohmann_json::nlohmann_json)
endif()
