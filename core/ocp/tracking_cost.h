#pragma once
// The MPC cost (paper eq:mpc_cost):
//
//   J = sum_{k=0}^{N-1} ||x(k+1) - x_ref||^2_{Q_k} + ||u(k)||^2_{R1} + ||u(k) - u(k-1)||^2_{R2}
//
// with diagonal weights, Q_k = Q_stage for k < N-1 and Q_terminal for k = N-1. u(-1) and x_ref
// are set before each solve. Defaults (docs/problem.md section 2.2): R1 = 0, R2 = diag(0, 1e-4),
// Q_stage = 0, Q_terminal = 0.1 on v (the paper's diag[0,0,0.1,0] is read as a weight on v).
#include <Eigen/Dense>

#include "core/ocp/nlp.h"
#include "core/ocp/ocp_layout.h"

namespace drcmpc {

struct CostWeights {
  Eigen::Vector2d R1 = Eigen::Vector2d::Zero();                // on [a, delta]
  Eigen::Vector2d R2 = Eigen::Vector2d(0.0, 1e-4);             // on [da, ddelta]
  Eigen::Vector4d Q_stage = Eigen::Vector4d::Zero();           // on x(1..N-1) - x_ref
  Eigen::Vector4d Q_terminal = Eigen::Vector4d(0, 0, 0, 0.1);  // on x(N) - x_ref
};

class TrackingCost final : public CostTerm {
 public:
  TrackingCost(const OcpLayout& layout, const CostWeights& w) : layout_(layout), w_(w) {}
  std::string name() const override { return "tracking_cost"; }
  void setParameters(const Eigen::Vector2d& u_prev, const Eigen::Vector4d& x_ref) {
    u_prev_ = u_prev;
    x_ref_ = x_ref;
  }
  double value(const Eigen::VectorXd& x) const override;
  void addGradient(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> grad) const override;
  void hessianStructure(std::vector<SparseEntry>& out) const override;
  void hessianValues(const Eigen::VectorXd& x, double scale, double* vals) const override;

 private:
  const Eigen::Vector4d& Q(int k) const {
    return k == layout_.horizon - 1 ? w_.Q_terminal : w_.Q_stage;
  }
  OcpLayout layout_;
  CostWeights w_;
  Eigen::Vector2d u_prev_ = Eigen::Vector2d::Zero();
  Eigen::Vector4d x_ref_ = Eigen::Vector4d::Zero();
};

// Exact L1 penalty rho * sum sigma on the soft problem's slacks (sigma >= 0 by bounds), which
// makes the softened problem's solution equal the hard one's whenever that is feasible and
// rho exceeds the constraints' multipliers.
class L1PenaltyCost final : public CostTerm {
 public:
  L1PenaltyCost(const OcpLayout& layout, double rho) : layout_(layout), rho_(rho) {}
  std::string name() const override { return "l1_penalty"; }
  double value(const Eigen::VectorXd& x) const override;
  void addGradient(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> grad) const override;
  void hessianStructure(std::vector<SparseEntry>&) const override {}
  void hessianValues(const Eigen::VectorXd&, double, double*) const override {}

 private:
  OcpLayout layout_;
  double rho_;
};

}  // namespace drcmpc
