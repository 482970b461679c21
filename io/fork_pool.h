#pragma once
// Parallel work in child processes. Ipopt's linear solver (MUMPS) is not thread-safe, so one
// process solves one problem at a time (core/solver/ipopt_solver.cpp serialises them); work that
// should use every core - data generation, the study - runs in forked workers instead.
//
// forkMap runs task(0 .. count-1) in `workers` child processes (task n in worker n mod
// workers, so who runs what is fixed) and returns the tasks' results in index order. Each
// result is a string the child sends back through a pipe. A task that throws fails the whole
// map with its message; a child that dies (a signal, exit) fails it naming the worker.
//
// Call it from a single-threaded parent (fork copies only the calling thread). workers <= 1
// runs the tasks in this process, without forking.
#include <functional>
#include <string>
#include <vector>

namespace drcmpc {

// progress(done, count) is called in the parent as results arrive.
std::vector<std::string> forkMap(int count, int workers,
                                 const std::function<std::string(int)>& task,
                                 const std::function<void(int, int)>& progress = {});

// The number of online cores (at least 1).
int coreCount();

}  // namespace drcmpc
