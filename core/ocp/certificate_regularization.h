#pragma once
// A small proximal term on DRCMPC's certificate variables (w, t, g0 of every DR block):
//
//   R(x) = (rho / 2) * sum_{o, i} ( ||w_{o,i}||^2 + t_{o,i}^2 + g0_{o,i}^2 )
//
// Why: the certificates enter the cost nowhere else, so the Lagrangian has almost no curvature
// along them (only eps * lambda / ||w|| from the smoothed norm), while k(z)^T M w couples them
// bilinearly to the plan. Ipopt then takes long steps along the flat directions, the bilinear
// term turns them into large constraint violations, and the iterates cycle at a fixed mu
// (Scenario II: 18% of steps hit the 500-iteration limit). The term makes the problem strongly
// convex in the certificates. It never changes what is feasible: every constraint is kept
// exactly, so a plan that satisfies them is certified as before; only the choice among
// certificates, and by at most rho * |certificates|^2 / 2 the plan's cost, moves.
#include "core/ocp/nlp.h"
#include "core/ocp/ocp_layout.h"

namespace drcmpc {

class CertificateRegularization final : public CostTerm {
 public:
  CertificateRegularization(const OcpLayout& layout, double rho);
  std::string name() const override { return "certificate_regularization"; }
  double value(const Eigen::VectorXd& x) const override;
  void addGradient(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> grad) const override;
  void hessianStructure(std::vector<SparseEntry>& out) const override;
  void hessianValues(const Eigen::VectorXd& x, double scale, double* vals) const override;

 private:
  std::vector<int> vars_;  // every certificate variable's index
  double rho_;
};

}  // namespace drcmpc
