# Benchmarks, not timed tests: targets are checked here and recorded in docs/benchmarks.md.
add_executable(plan_bench plan_bench.cpp)
target_link_libraries(plan_bench PRIVATE drcmpc_core drcmpc_trainer benchmark::benchmark)
