# The core: the apps' argument parser, atomic output files, append-only logs, staged folders,
# scratch folders, stop signals (POSIX only), the status line of long runs, Student's t.
hudor_add_test(hudor_core_tests SOURCES test_arguments.cpp test_files.cpp test_random.cpp test_statistics.cpp test_status_line.cpp)
add_executable(hudor_test_signal_child signal_child.cpp)
target_link_libraries(hudor_test_signal_child PRIVATE hudor::hudor hudor_warnings)
hudor_add_test(hudor_core_signal_tests SOURCES test_signals.cpp DEFINITIONS HUDOR_SIGNAL_CHILD="$<TARGET_FILE:hudor_test_signal_child>")
add_dependencies(hudor_core_signal_tests hudor_test_signal_child)
