#include "core/ocp/certificate_regularization.h"

namespace drcmpc {

CertificateRegularization::CertificateRegularization(const OcpLayout& layout, double rho)
    : rho_(rho) {
  if (!layout.hasDr()) return;
  for (int o = 0; o < layout.obstacles; ++o)
    for (int i = 1; i <= layout.horizon; ++i)
      for (int v = layout.drBlock(o, i); v <= layout.drG0(o, i); ++v) vars_.push_back(v);
}

double CertificateRegularization::value(const Eigen::VectorXd& x) const {
  double s = 0.0;
  for (int v : vars_) s += x[v] * x[v];
  return 0.5 * rho_ * s;
}

void CertificateRegularization::addGradient(const Eigen::VectorXd& x,
                                            Eigen::Ref<Eigen::VectorXd> grad) const {
  for (int v : vars_) grad[v] += rho_ * x[v];
}

void CertificateRegularization::hessianStructure(std::vector<SparseEntry>& out) const {
  for (int v : vars_) out.push_back({v, v});
}

void CertificateRegularization::hessianValues(const Eigen::VectorXd&, double scale,
                                              double* vals) const {
  for (size_t k = 0; k < vars_.size(); ++k) vals[k] = scale * rho_;
}

}  // namespace drcmpc
