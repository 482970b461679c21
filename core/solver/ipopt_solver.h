#pragma once
// The only bridge to Ipopt (no Ipopt header leaks out of ipopt_solver.cpp). Solves an Nlp from a
// given primal (and optionally primal-dual) start and maps Ipopt's return codes to SolveStatus.
// One IpoptSolver per Nlp: the application, its options and the TNLP are made once.
#include <Eigen/Dense>
#include <memory>
#include <string>

#include "core/ocp/nlp.h"
#include "core/solver/solver_options.h"

namespace drcmpc {

enum class SolveStatus {
  Solved,            // converged to `tolerance`
  SolvedAcceptable,  // converged to `acceptable_tolerance` only
  Infeasible,        // Ipopt: locally infeasible
  MaxIterations,
  TimeLimit,
  Failed,  // any other Ipopt failure (restoration failed, evaluation error, ...)
};
const char* toString(SolveStatus s);

struct SolveSummary {
  SolveStatus status = SolveStatus::Failed;
  std::string message;
  int iterations = 0;
  // Points at which the NLP could not be evaluated (a value, gradient, Jacobian or Hessian not
  // finite): reported to Ipopt as evaluation errors, so that it shortened its step.
  int evaluation_errors = 0;
  double objective = 0.0;
  double solve_ms = 0.0;
  bool usable() const {
    return status == SolveStatus::Solved || status == SolveStatus::SolvedAcceptable;
  }
};

// A primal-dual point in Ipopt's terms: x, bound multipliers z_L/z_U, constraint multipliers.
struct PrimalDual {
  Eigen::VectorXd x, z_L, z_U, lambda;
  bool has_multipliers = false;
};

class IpoptSolver {
 public:
  // Throws std::invalid_argument on invalid options.
  IpoptSolver(const Nlp& nlp, const SolverOptions& options);
  ~IpoptSolver();
  IpoptSolver(const IpoptSolver&) = delete;
  IpoptSolver& operator=(const IpoptSolver&) = delete;

  // Starts from `point` (multipliers used when has_multipliers and warm is true) and writes the
  // final iterate back into it. Never throws.
  SolveSummary solve(PrimalDual& point, bool warm);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace drcmpc
