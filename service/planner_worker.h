#pragma once
// A planner process: the service's unit of parallel planning.
//
// Why processes and not threads: Ipopt 3.11 solves with MUMPS, whose Fortran modules keep
// global state (DMUMPS_LOAD_INIT, the sequential MPI stub), so two solves at once in one process
// corrupt each other and abort ("Attempt to DEALLOCATE unallocated 'buf_load_recv'"). Each
// worker is therefore `drcmpc-service --planner-worker ...`, started by the service, owning its
// planners (a PlannerSuite per model version it serves, NLPs built once) and solving one request
// at a time; a crash takes down one worker, which the service restarts.
//
// It reads frames of service/worker_protocol.h on fd until the service closes it, and ignores
// SIGINT/SIGTERM (a Ctrl-C reaches the whole process group; shutdown is the service's to run).
#include <string>

namespace drcmpc::service {

struct PlannerWorkerSetup {
  int fd = -1;                 // the socket to the service
  std::string planner_config;  // "" : built-in defaults
  std::string store_root;      // models are loaded from here by exact version
  std::string warm_model;      // "name@version" built at start, or ""
  int parent_pid = 0;          // the service: the worker exits if it is not its parent any more
};

// Returns the process exit status.
int runPlannerWorker(const PlannerWorkerSetup& setup);

}  // namespace drcmpc::service
