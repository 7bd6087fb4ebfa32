# The experiment stage's run files: training logs, their re-reading for plots, run.json, the
# command-line parser (OpenCV through the pipeline's trainer, nlohmann-json).
find_package(nlohmann_json 3 QUIET)
if(TARGET hudor::vision AND nlohmann_json_FOUND)
  hudor_add_test(hudor_experiment_tests SOURCES test_run_files.cpp LIBS hudor::vision nlohmann_json::nlohmann_json)
endif()

# The experiment stage on the simulated tasks (the human demonstrations, the replay, the gap
# grid): what tests/sim needs, the MuJoCo scenes with OSMesa and the generated JACO + Allegro.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(OSMESA QUIET IMPORTED_TARGET osmesa)
endif()
if(TARGET hudor::mujoco AND TARGET hudor::vision AND OSMESA_FOUND AND nlohmann_json_FOUND
   AND EXISTS ${PROJECT_SOURCE_DIR}/include/hudor/robots/jaco_allegro.hpp)
  hudor_add_test(hudor_experiment_sim_tests SOURCES test_human_demo.cpp
    LIBS hudor::mujoco hudor::vision PkgConfig::OSMESA nlohmann_json::nlohmann_json)
endif()
