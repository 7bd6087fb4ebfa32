hudor_add_bench(hudor-bench-bc SOURCES bench_vqbet.cpp)
target_include_directories(hudor-bench-bc PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
# Built for the same instruction set as hudor-bench-policy when that option is on (PyTorch runs
# AVX2 / FMA kernels here; bench/policy/CMakeLists.txt).
if(HUDOR_BENCH_POLICY_AVX2 AND HUDOR_HAVE_AVX2_FMA_FLAGS AND NOT HUDOR_NATIVE)
  target_compile_options(hudor-bench-bc PRIVATE -mavx2 -mfma)
endif()
