#pragma once
// Runs tasks 0..count-1 in `workers` child processes, handing each idle worker the next task
// (runs differ in cost by two orders of magnitude, so a fixed split would leave one worker
// busy long after the others). Processes, not threads: Ipopt's linear solver (MUMPS) is not
// thread-safe, and a run that crashes its process must not take the study with it.
//
//   - each child is forked once and runs many tasks, so what it builds lazily (a Simulator and
//     its NLPs) is reused from task to task
//   - a task returns a string (sent back through a pipe) or throws (its message comes back as
//     a failure); a child that dies mid-task (a signal, exit) is reported as that task's failure
//     and replaced if tasks remain
//   - children die with the parent (PR_SET_PDEATHSIG): a killed study leaves no orphans writing
//     into its directory
// Call from a single-threaded parent (fork copies only the calling thread).
#include <functional>
#include <string>

namespace drcmpc {

// on_result(index, ok, body) runs in the parent as each task finishes (body: the result, or
// the failure's message).
void runInProcesses(int count, int workers, const std::function<std::string(int)>& task,
                    const std::function<void(int, bool, const std::string&)>& on_result);

}  // namespace drcmpc
