# Process-wide settings for programs that solve with Ipopt (tuning/ipopt_tuning.cpp says what
# and why): Ipopt's timers read the vDSO clock, and the allocator keeps Ipopt's workspaces out
# of mmap. Not part of drcmpc_core, so that the library has no global side effects; a program
# opts in with drcmpc_use_ipopt_tuning(target). The programs that do: drcmpc, drcmpc-service
# (and its planner worker processes, the same binary), plan_bench, service_bench, and the test
# binaries (so that they time solves as the programs do).
add_library(drcmpc_ipopt_tuning OBJECT ipopt_tuning.cpp)
target_link_libraries(drcmpc_ipopt_tuning PRIVATE PkgConfig::IPOPT)

function(drcmpc_use_ipopt_tuning target)
  target_sources(${target} PRIVATE $<TARGET_OBJECTS:drcmpc_ipopt_tuning>)
  # Let Ipopt's PLT calls to its timers resolve to the definitions in the executable.
  target_link_options(${target} PRIVATE "LINKER:--export-dynamic-symbol=_ZN5Ipopt7CpuTimeEv"
                      "LINKER:--export-dynamic-symbol=_ZN5Ipopt7SysTimeEv")
endfunction()
