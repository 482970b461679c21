#pragma once
// Dynamics as equality constraints, one row per state component and step:
//
//   g_{4k+c} = x_c(k+1) - f_c(x(k), u(k)) = 0,   k = 0..N-1   (f: core/model/bicycle.h)
//
// x(0) is a parameter, so step 0 has no Jacobian or Hessian entries in x.
#include "core/model/bicycle.h"
#include "core/ocp/nlp.h"
#include "core/ocp/ocp_layout.h"

namespace drcmpc {

class DynamicsConstraint final : public ConstraintSet {
 public:
  DynamicsConstraint(const OcpLayout& layout, const BicycleModel& model)
      : layout_(layout), model_(model) {}
  std::string name() const override { return "dynamics"; }
  int rows() const override { return 4 * layout_.horizon; }
  void setInitialState(const State& x0) { x0_ = x0; }
  void bounds(Eigen::Ref<Eigen::VectorXd> lo, Eigen::Ref<Eigen::VectorXd> hi) const override {
    lo.setZero();
    hi.setZero();
  }
  void values(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> g) const override;
  void jacobianStructure(std::vector<SparseEntry>& out) const override;
  void jacobianValues(const Eigen::VectorXd& x, double* vals) const override;
  void hessianStructure(std::vector<SparseEntry>& out) const override;
  void hessianValues(const Eigen::VectorXd& x, const Eigen::Ref<const Eigen::VectorXd>& lambda,
                     double* vals) const override;

 private:
  State stateAt(const Eigen::VectorXd& x, int k) const {
    return k == 0 ? x0_ : State(x.segment<4>(layout_.x(k, 0)));
  }
  // The variable index of column j of step k's [x u] (k >= 1 for x).
  int varOf(int k, int j) const { return j < 4 ? layout_.x(k, j) : layout_.u(k, j - 4); }
  OcpLayout layout_;
  BicycleModel model_;
  State x0_ = State::Zero();
};

}  // namespace drcmpc
