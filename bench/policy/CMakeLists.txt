if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench_drqv2.cpp)
  hudor_add_bench(hudor-bench-policy SOURCES bench_drqv2.cpp)
  # PyTorch runs AVX2 / FMA kernels here (torch's "CPU capability usage: AVX2", OpenBLAS with
  # OPENBLAS_CORETYPE=Haswell); for a like-for-like comparison the benchmark may be compiled for
  # the same instruction set. OFF measures the project's portable (SSE2) flags.
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag("-mavx2 -mfma" HUDOR_HAVE_AVX2_FMA_FLAGS)
  option(HUDOR_BENCH_POLICY_AVX2 "Compile hudor-bench-policy with -mavx2 -mfma" ON)
  if(HUDOR_BENCH_POLICY_AVX2 AND HUDOR_HAVE_AVX2_FMA_FLAGS AND NOT HUDOR_NATIVE)
    target_compile_options(hudor-bench-policy PRIVATE -mavx2 -mfma)
  endif()
endif()
