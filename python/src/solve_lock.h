#pragma once
// Concurrency of the module. MUMPS (Ipopt's linear solver) keeps state in Fortran module
// variables and is not thread-safe, and a planner's warm start is state of its own: so every call
// that solves or changes a planner (Planner.plan, reset_warm_start, simulate, train) holds one
// process-wide lock for its whole duration, with the GIL released. Python threads may therefore
// call any of them at once, on one planner or on several: the calls run one after another, and
// other Python code runs meanwhile. Parallel solving takes processes (multiprocessing), as in the
// C++ programs (io/process_pool.h).
//
// Order, always: release the GIL, then take the lock (SolveSection does both). A thread holding
// the lock may take the GIL back (train()'s progress callback): no thread ever waits for the lock
// while it holds the GIL, so the two never deadlock.
#include <pybind11/pybind11.h>

#include <mutex>

namespace drcmpc::python {

inline std::mutex& solveMutex() {
  static std::mutex m;
  return m;
}

class SolveSection {
 public:
  SolveSection() : lock_(solveMutex()) {}

 private:
  pybind11::gil_scoped_release release_;  // constructed first: the GIL goes before the lock
  std::lock_guard<std::mutex> lock_;
};

}  // namespace drcmpc::python
