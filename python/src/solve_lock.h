#pragma once
// Concurrency of the module. MUMPS (Ipopt's linear solver) keeps state in Fortran module
// variables and is not thread-safe, and a planner's warm start is state of its own: so every call
// that solves or changes a planner (Planner(...) and its destruction, Planner.plan,
// reset_warm_start, simulate, train) holds one process-wide lock for its whole duration, with the
// GIL released. Python threads may therefore
// call any of them at once, on one planner or on several: the calls run one after another, and
// other Python code runs meanwhile. Parallel solving takes processes (multiprocessing), as in the
// C++ programs (io/process_pool.h).
//
// Order, always: release the GIL, then take the lock (SolveSection does both). A thread holding
// the lock may take the GIL back (train()'s progress callback): no thread ever waits for the lock
// while it holds the GIL, so the two never deadlock. The one way back in is the callback itself:
// it runs while train() holds the lock (on train()'s thread or a fitting thread train() waits
// for), so a solve started from it would wait for itself. InCallback marks that code, and
// SolveSection refuses it with a RuntimeError instead of hanging.
#include <pybind11/pybind11.h>

#include <mutex>
#include <stdexcept>

namespace drcmpc::python {

inline std::mutex& solveMutex() {
  static std::mutex m;
  return m;
}

// Whether this thread is running train()'s progress callback.
inline bool& inTrainingCallback() {
  thread_local bool inside = false;
  return inside;
}

// Marks this thread as running train()'s progress callback for its lifetime.
class InCallback {
 public:
  InCallback() { inTrainingCallback() = true; }
  ~InCallback() { inTrainingCallback() = false; }
  InCallback(const InCallback&) = delete;
  InCallback& operator=(const InCallback&) = delete;
};

class SolveSection {
 public:
  SolveSection() : refused_(refuseInsideCallback()), lock_(solveMutex()) {}

 private:
  static bool refuseInsideCallback() {
    if (inTrainingCallback())
      throw std::runtime_error(
          "drcmpc: planners, simulate() and train() cannot be used from train()'s progress "
          "callback (train() holds the solver for the whole job)");
    return false;
  }
  bool refused_;                          // checked first, with the GIL still held
  pybind11::gil_scoped_release release_;  // then the GIL goes, before the lock
  std::lock_guard<std::mutex> lock_;
};

}  // namespace drcmpc::python
