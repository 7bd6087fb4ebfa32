# Parser fuzzing (issue 14): the URDF reader and generator, .npy tracks, demonstration folders,
# calibrations, task files and checkpoints each get >= 1,000 mutated inputs and must refuse them
# cleanly. Eigen, nlohmann-json and the codegen library only; also run under scripts/test.sh --sanitize.
find_package(nlohmann_json 3 QUIET)
if(TARGET hudor_codegen_core AND nlohmann_json_FOUND)
  hudor_add_test(hudor_fuzz_tests SOURCES test_parser_fuzz.cpp LIBS hudor_codegen_core nlohmann_json::nlohmann_json)
endif()
