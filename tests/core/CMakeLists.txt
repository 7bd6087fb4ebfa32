# The core: atomic output files, append-only logs, staged folders, scratch folders (POSIX only).
hudor_add_test(hudor_core_tests SOURCES test_files.cpp test_random.cpp)
