// Process-wide settings for programs that solve with Ipopt, kept out of the planning library so
// that linking drcmpc_core changes nothing about a program's clock or allocator. A program opts
// in by linking this piece (drcmpc_use_ipopt_tuning(target) in tuning/CMakeLists.txt, which says
// which programs do); docs/design.md ("Ipopt's timers") has the measurements.
//
// 1. Ipopt's timers. Ipopt 3.11 times every phase of every iteration with getrusage
//    (Ipopt::CpuTime/SysTime, about a hundred calls an iteration); on these VMs that system call
//    alone was 40% of a small solve. Ipopt calls both through its PLT, so the definitions below
//    take their place in a program that links this file and exports them (the link flags of
//    drcmpc_use_ipopt_tuning). CpuTime then reads the monotonic clock through the vDSO:
//    max_cpu_time becomes a wall-clock deadline, which is what a planner's per-solve deadline
//    should be anyway. Ipopt's timing statistics lose their system-time share.
// 2. The allocator. Ipopt's per-factorisation workspaces are large; keeping them out of mmap
//    avoids a page-fault storm on every solve (measured on Ipopt's HS071 example: 4.6 ms ->
//    3.1 ms a solve). Set once, before main, for the whole process.
#include <malloc.h>
#include <time.h>
#include <IpUtils.hpp>

namespace Ipopt {
Number CpuTime() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<Number>(ts.tv_sec) + 1e-9 * static_cast<Number>(ts.tv_nsec);
}
Number SysTime() { return 0.0; }
}  // namespace Ipopt

namespace {

[[maybe_unused]] const bool kAllocatorTuned = [] {
  mallopt(M_MMAP_THRESHOLD, 64 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 256 * 1024 * 1024);
  return true;
}();

}  // namespace
