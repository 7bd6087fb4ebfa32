# A test that cannot run fails with its reason (cmake -DREASON=... -P fail.cmake).
message(FATAL_ERROR "${REASON}")
