set(_policy_tests test_network.cpp test_replay_exploration.cpp test_drqv2.cpp)
list(FILTER _policy_tests INCLUDE REGEX ".")
set(_policy_sources)
foreach(_f IN LISTS _policy_tests)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_f})
    list(APPEND _policy_sources ${_f})
  endif()
endforeach()
hudor_add_test(hudor-test-policy SOURCES ${_policy_sources})

# Its own executable: it replaces the global operator new to count allocations and turns on
# Eigen's run-time malloc check.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test_no_allocation.cpp)
  hudor_add_test(hudor-test-policy-alloc SOURCES test_no_allocation.cpp)
endif()
