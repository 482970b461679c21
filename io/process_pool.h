#pragma once
// Parallel work in forked child processes for batch jobs: data generation and the study. (The
// service's planner processes are not these: they are long-lived, fork+exec'ed so that a
// multithreaded service forks safely, answer one request at a time over a socket and are
// restarted when they die: service/worker_process.h.) Processes, not threads: Ipopt's linear solver (MUMPS) is not thread-safe (a process solves one
// problem at a time, core/solver/ipopt_solver.cpp), and a task that crashes its process must not
// take the caller with it.
//
// runInProcesses runs task(0 .. count-1) in `workers` forked children:
//   - each child is forked once and runs many tasks, so what it builds lazily (a Simulator and
//     its NLPs) is reused from task to task
//   - Schedule::NextIdle hands each idle worker the next task (runs differ in cost by two orders
//     of magnitude, so a fixed split would leave one worker busy long after the others);
//     Schedule::Fixed gives task n to worker n mod workers, so which tasks share a process (and
//     what it carries from one to the next) does not depend on timing
//   - a task returns a string (sent back in a frame, io/fd_io.h) or throws (its message comes
//     back as a failure); a child that dies mid-task (a signal, exit) is reported as that task's
//     failure and replaced if tasks remain
//   - on_result(index, ok, body) runs in the parent as each task finishes (body: the result, or
//     the failure's message), so a caller can stream results; if it throws, the workers are
//     killed and the exception propagates
//   - children die with the parent (PR_SET_PDEATHSIG): a killed study leaves no orphans
// Call from a single-threaded parent (fork copies only the calling thread).
#include <functional>
#include <string>
#include <vector>

namespace drcmpc {

enum class Schedule { NextIdle, Fixed };

void runInProcesses(int count, int workers, const std::function<std::string(int)>& task,
                    const std::function<void(int, bool, const std::string&)>& on_result,
                    Schedule schedule = Schedule::NextIdle);

// All results in task order (Schedule::Fixed). The first failure stops the workers and throws
// std::runtime_error "task N: why". progress(done, count) is called in the parent as results
// arrive. workers <= 1 runs the tasks in this process, without forking.
std::vector<std::string> forkMap(int count, int workers,
                                 const std::function<std::string(int)>& task,
                                 const std::function<void(int, int)>& progress = {});

// The number of online cores (at least 1).
int coreCount();

}  // namespace drcmpc
