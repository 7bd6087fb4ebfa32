hudor_add_test(hudor_test_ik SOURCES test_ik_solvers.cpp)
