#include "core/solver/ipopt_solver.h"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include <chrono>
#include <cmath>
#include <mutex>
#include <stdexcept>

namespace drcmpc {
namespace {

// MUMPS keeps state in Fortran module variables and is not thread-safe (its load-balancing
// module fails with "PB allocation in DMUMPS_LOAD_INIT" when two solves overlap; see also
// coin-or/Ipopt#733). Every solve in a process therefore takes this lock: threads are safe, and
// parallel solving uses processes (io/process_pool.h, the service's worker processes). Ipopt's
// deadline starts inside OptimizeTNLP, so time spent waiting here does not count against it.
std::mutex& mumpsMutex() {
  static std::mutex m;
  return m;
}

}  // namespace

bool SolverOptions::isValid(std::string* error) const {
  auto bad = [&](const char* field, const char* why) {
    if (error) *error = std::string(field) + ": " + why;
    return false;
  };
  if (!(tolerance > 0)) return bad("tolerance", "must be > 0");
  if (!(constraint_tolerance > 0)) return bad("constraint_tolerance", "must be > 0");
  if (!(acceptable_tolerance >= tolerance))
    return bad("acceptable_tolerance", "must be >= tolerance");
  if (max_iterations < 1) return bad("max_iterations", "must be >= 1");
  if (!(max_cpu_time > 0)) return bad("max_cpu_time", "must be > 0 seconds");
  if (mu_strategy != "monotone" && mu_strategy != "adaptive")
    return bad("mu_strategy", "must be 'monotone' or 'adaptive'");
  if (!(mu_init_warm > 0)) return bad("mu_init_warm", "must be > 0");
  if (!(warm_start_bound_push > 0)) return bad("warm_start_bound_push", "must be > 0");
  if (mumps_mem_percent < 0) return bad("mumps_mem_percent", "must be >= 0");
  if (!(mumps_pivtol >= 0 && mumps_pivtol <= 1)) return bad("mumps_pivtol", "must be in [0, 1]");
  if (print_level < 0 || print_level > 12) return bad("print_level", "must be in [0, 12]");
  return true;
}

const char* toString(SolveStatus s) {
  switch (s) {
    case SolveStatus::Solved:
      return "solved";
    case SolveStatus::SolvedAcceptable:
      return "solved_acceptable";
    case SolveStatus::Infeasible:
      return "infeasible";
    case SolveStatus::MaxIterations:
      return "max_iterations";
    case SolveStatus::TimeLimit:
      return "time_limit";
    case SolveStatus::Failed:
      return "failed";
  }
  return "failed";
}

namespace {

using Ipopt::Index;
using Ipopt::Number;

double toIpopt(double v) {
  if (v == std::numeric_limits<double>::infinity()) return 2e19;
  if (v == -std::numeric_limits<double>::infinity()) return -2e19;
  return v;
}

class NlpAdapter final : public Ipopt::TNLP {
 public:
  explicit NlpAdapter(const Nlp& nlp) : nlp_(nlp), x_(nlp.variables()) {}
  PrimalDual* point = nullptr;
  bool warm = false;
  double final_objective = 0.0;
  int evaluation_errors = 0;  // this solve's (reset before each)
  int iterations = 0;         // the last iteration the callback saw

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = nlp_.variables();
    m = nlp_.constraints();
    nnz_jac = static_cast<Index>(nlp_.jacobianStructure().size());
    nnz_h = static_cast<Index>(nlp_.hessianStructure().size());
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    for (Index k = 0; k < n; ++k) {
      x_l[k] = toIpopt(nlp_.lowerBounds()[k]);
      x_u[k] = toIpopt(nlp_.upperBounds()[k]);
    }
    Eigen::Map<Eigen::VectorXd> lo(g_l, m), hi(g_u, m);
    nlp_.constraintBounds(lo, hi);
    for (Index k = 0; k < m; ++k) {
      g_l[k] = toIpopt(g_l[k]);
      g_u[k] = toIpopt(g_u[k]);
    }
    return true;
  }
  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_L, Number* z_U,
                          Index m, bool init_lambda, Number* lambda) override {
    if (init_x) Eigen::Map<Eigen::VectorXd>(x, n) = point->x;
    if (init_z) {
      if (!point->has_multipliers) return false;
      Eigen::Map<Eigen::VectorXd>(z_L, n) = point->z_L;
      Eigen::Map<Eigen::VectorXd>(z_U, n) = point->z_U;
    }
    if (init_lambda) {
      if (!point->has_multipliers) return false;
      Eigen::Map<Eigen::VectorXd>(lambda, m) = point->lambda;
    }
    return true;
  }
  // Every evaluation that is not finite is an evaluation error for Ipopt (it backtracks) and is
  // counted: no NaN or Inf is used as a value.
  bool eval_f(Index n, const Number* x, bool, Number& f) override {
    f = nlp_.objective(load(n, x));
    return finite(std::isfinite(f));
  }
  bool eval_grad_f(Index n, const Number* x, bool, Number* g) override {
    Eigen::Map<Eigen::VectorXd> grad(g, n);
    nlp_.gradient(load(n, x), grad);
    return finite(grad.allFinite());
  }
  bool eval_g(Index n, const Number* x, bool, Index m, Number* g) override {
    Eigen::Map<Eigen::VectorXd> gv(g, m);
    nlp_.constraintValues(load(n, x), gv);
    return finite(gv.allFinite());
  }
  bool eval_jac_g(Index n, const Number* x, bool, Index, Index nele, Index* iRow, Index* jCol,
                  Number* values) override {
    if (values == nullptr) {
      const auto& s = nlp_.jacobianStructure();
      for (Index k = 0; k < nele; ++k) {
        iRow[k] = s[static_cast<size_t>(k)].row;
        jCol[k] = s[static_cast<size_t>(k)].col;
      }
      return true;
    }
    nlp_.jacobianValues(load(n, x), values);
    return finite(Eigen::Map<const Eigen::VectorXd>(values, nele).allFinite());
  }
  bool eval_h(Index n, const Number* x, bool, Number obj_factor, Index m, const Number* lambda,
              bool, Index nele, Index* iRow, Index* jCol, Number* values) override {
    if (values == nullptr) {
      const auto& s = nlp_.hessianStructure();
      for (Index k = 0; k < nele; ++k) {
        iRow[k] = s[static_cast<size_t>(k)].row;
        jCol[k] = s[static_cast<size_t>(k)].col;
      }
      return true;
    }
    nlp_.hessianValues(load(n, x), obj_factor, Eigen::Map<const Eigen::VectorXd>(lambda, m),
                       values);
    return finite(Eigen::Map<const Eigen::VectorXd>(values, nele).allFinite());
  }
  // Iterations as Ipopt reports them to the callback: its Statistics() are not valid after a
  // solve that stopped on an error, which would log such an attempt as 0 iterations.
  bool intermediate_callback(Ipopt::AlgorithmMode, Index iter, Number, Number, Number, Number,
                             Number, Number, Number, Number, Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    iterations = static_cast<int>(iter);
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number* z_L,
                         const Number* z_U, Index m, const Number*, const Number* lambda,
                         Number obj_value, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    point->x = Eigen::Map<const Eigen::VectorXd>(x, n);
    point->z_L = Eigen::Map<const Eigen::VectorXd>(z_L, n);
    point->z_U = Eigen::Map<const Eigen::VectorXd>(z_U, n);
    point->lambda = Eigen::Map<const Eigen::VectorXd>(lambda, m);
    point->has_multipliers = true;
    final_objective = obj_value;
  }

 private:
  bool finite(bool ok) {
    if (!ok) ++evaluation_errors;
    return ok;
  }
  const Eigen::VectorXd& load(Index n, const Number* x) {
    x_ = Eigen::Map<const Eigen::VectorXd>(x, n);
    return x_;
  }
  const Nlp& nlp_;
  Eigen::VectorXd x_;
};

SolveStatus mapStatus(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded:
      return SolveStatus::Solved;
    case Ipopt::Solved_To_Acceptable_Level:
      return SolveStatus::SolvedAcceptable;
    case Ipopt::Infeasible_Problem_Detected:
      return SolveStatus::Infeasible;
    case Ipopt::Maximum_Iterations_Exceeded:
      return SolveStatus::MaxIterations;
    case Ipopt::Maximum_CpuTime_Exceeded:
      return SolveStatus::TimeLimit;
    default:
      return SolveStatus::Failed;
  }
}

}  // namespace

struct IpoptSolver::Impl {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  Ipopt::SmartPtr<NlpAdapter> tnlp;
  SolverOptions options;
};

IpoptSolver::IpoptSolver(const Nlp& nlp, const SolverOptions& options)
    : impl_(std::make_unique<Impl>()) {
  std::string err;
  if (!options.isValid(&err)) throw std::invalid_argument("solver options: " + err);
  impl_->options = options;
  impl_->tnlp = new NlpAdapter(nlp);
  impl_->app = IpoptApplicationFactory();
  auto o = impl_->app->Options();
  // An empty option file name stops Ipopt from reading a stray ./ipopt.opt.
  o->SetStringValue("option_file_name", "");
  o->SetStringValue("sb", "yes");
  o->SetIntegerValue("print_level", options.print_level);
  o->SetStringValue("hessian_approximation", "exact");
  o->SetStringValue("linear_solver", "mumps");
  o->SetNumericValue("tol", options.tolerance);
  o->SetNumericValue("constr_viol_tol", options.constraint_tolerance);
  o->SetNumericValue("acceptable_tol", options.acceptable_tolerance);
  // "Solved to acceptable level" relaxes the KKT tolerance, not feasibility: Ipopt's default
  // (1e-2) let an acceptable point violate a safety row by 1e-2 m^2. The planner checks every
  // returned plan to constraint_tolerance anyway (core/planner/plan_check.h).
  o->SetNumericValue("acceptable_constr_viol_tol", options.constraint_tolerance);
  o->SetIntegerValue("max_iter", options.max_iterations);
  o->SetNumericValue("max_cpu_time", options.max_cpu_time);
  o->SetStringValue("mu_strategy", options.mu_strategy);
  o->SetIntegerValue("mumps_mem_percent", options.mumps_mem_percent);
  o->SetNumericValue("mumps_pivtol", options.mumps_pivtol);
  o->SetNumericValue("warm_start_bound_push", options.warm_start_bound_push);
  o->SetNumericValue("warm_start_mult_bound_push", options.warm_start_bound_push);
  o->SetNumericValue("warm_start_slack_bound_push", options.warm_start_bound_push);
  if (impl_->app->Initialize() != Ipopt::Solve_Succeeded)
    throw std::runtime_error("Ipopt failed to initialise");
}

IpoptSolver::~IpoptSolver() = default;

SolveSummary IpoptSolver::solve(PrimalDual& point, bool warm) {
  SolveSummary out;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    const bool use_warm = warm && impl_->options.warm_start && point.has_multipliers;
    auto o = impl_->app->Options();
    o->SetStringValue("warm_start_init_point", use_warm ? "yes" : "no");
    o->SetNumericValue("mu_init", use_warm ? impl_->options.mu_init_warm : 0.1);
    impl_->tnlp->point = &point;
    impl_->tnlp->evaluation_errors = 0;
    impl_->tnlp->iterations = 0;
    std::unique_lock<std::mutex> lock(mumpsMutex());
    const Ipopt::ApplicationReturnStatus st = impl_->app->OptimizeTNLP(impl_->tnlp);
    lock.unlock();
    out.status = mapStatus(st);
    out.message = "ipopt status " + std::to_string(static_cast<int>(st));
    auto stats = impl_->app->Statistics();
    out.iterations = Ipopt::IsValid(stats) ? stats->IterationCount() : impl_->tnlp->iterations;
    out.evaluation_errors = impl_->tnlp->evaluation_errors;
    out.objective = impl_->tnlp->final_objective;
  } catch (const std::exception& e) {
    out.status = SolveStatus::Failed;
    out.message = std::string("solver exception: ") + e.what();
  } catch (...) {
    out.status = SolveStatus::Failed;
    out.message = "solver exception";
  }
  out.solve_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace drcmpc
