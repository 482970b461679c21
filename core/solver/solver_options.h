#pragma once
// Options of the NLP solver adapter, each documented where it is declared. Defaults are the
// planner's: tight tolerance, a hard per-solve deadline, warm starts on.
#include <string>

namespace drcmpc {

struct SolverOptions {
  double tolerance = 1e-8;             // Ipopt `tol`: scaled KKT error at convergence
  double constraint_tolerance = 1e-8;  // `constr_viol_tol` and `acceptable_constr_viol_tol`:
                                       // absolute constraint violation, also of plan checks
  double acceptable_tolerance = 1e-6;  // `acceptable_tol`: "solved to acceptable level"
  int max_iterations = 500;            // `max_iter` (the deadline is the real limit)
  double max_cpu_time = 0.5;           // `max_cpu_time` [s]: a per-solve deadline
  std::string mu_strategy =
      "monotone";                       // `mu_strategy`: monotone (measured faster here) | adaptive
  double mu_init_warm = 1e-6;           // `mu_init` on warm-started solves
  double warm_start_bound_push = 1e-8;  // `warm_start_bound_push` / `_mult_bound_push`
  int mumps_mem_percent = 100;          // `mumps_mem_percent`: MUMPS workspace headroom [%]
  double mumps_pivtol = 1e-6;           // `mumps_pivtol`
  int print_level = 0;                  // `print_level` (0 silences Ipopt)
  bool warm_start = true;               // use the previous (shifted) primal-dual solution

  // False (with a message naming the field) when an option is out of range.
  bool isValid(std::string* error) const;
};

}  // namespace drcmpc
