# The experiment stage's run files: training logs, their re-reading for plots, run.json, the
# command-line parser (OpenCV through the pipeline's trainer, nlohmann-json).
find_package(nlohmann_json 3 QUIET)
if(TARGET hudor::vision AND nlohmann_json_FOUND)
  hudor_add_test(hudor_experiment_tests SOURCES test_run_files.cpp LIBS hudor::vision nlohmann_json::nlohmann_json)
endif()
