# Benchmarks, not timed tests: targets are checked here and recorded in docs/benchmarks.md.
add_executable(plan_bench plan_bench.cpp)
target_link_libraries(plan_bench PRIVATE drcmpc_core drcmpc_trainer benchmark::benchmark)
drcmpc_use_ipopt_tuning(plan_bench)

# The service measured from real clients; starts drcmpc-service with the tests' harness.
if(TARGET drcmpc_service_harness)
  add_executable(service_bench service_bench.cpp)
  target_link_libraries(service_bench PRIVATE drcmpc_clients drcmpc_service_harness)
  drcmpc_use_ipopt_tuning(service_bench)
  # Hostile local clients (slow readers, rejected bodies, FIFOs, one user holding the per-peer
  # cap) against the real service: the table of docs/benchmarks.md "Hostile clients".
  add_executable(hostile_bench hostile_bench.cpp)
  target_link_libraries(hostile_bench PRIVATE drcmpc_service_harness)
endif()

# The worked example of docs/robustness.md (prints a markdown table; not a timing).
add_executable(robustness_example robustness_example.cpp)
target_link_libraries(robustness_example PRIVATE drcmpc_core drcmpc_io)

# The family of independent instances (bench/independent_instances.h): both DR formulations,
# cold and in a closed loop; prints a markdown table (docs/benchmarks.md, "Independent instances").
add_library(drcmpc_independent_instances STATIC independent_instances.cpp)
target_link_libraries(drcmpc_independent_instances PUBLIC drcmpc_core)
# Without tuning/: Ipopt's own CpuTime (process CPU time), so that --cpu is a CPU limit and the
# outcomes do not depend on the machine's load (tuning/ makes max_cpu_time a wall-clock deadline).
add_executable(family_bench family_bench.cpp)
target_link_libraries(family_bench PRIVATE drcmpc_independent_instances drcmpc_io)
