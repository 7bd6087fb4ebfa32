hudor_add_bench(hudor-bench-reward SOURCES bench_reward.cpp)
