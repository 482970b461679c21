#include "core/ocp/tracking_cost.h"

namespace drcmpc {

double TrackingCost::value(const Eigen::VectorXd& x) const {
  double J = 0.0;
  Eigen::Vector2d prev = u_prev_;
  for (int k = 0; k < layout_.horizon; ++k) {
    const Eigen::Vector2d u = x.segment<2>(layout_.u(k, 0));
    const Eigen::Vector4d e = x.segment<4>(layout_.x(k + 1, 0)) - x_ref_;
    J += e.cwiseProduct(Q(k)).dot(e) + u.cwiseProduct(w_.R1).dot(u) +
         (u - prev).cwiseProduct(w_.R2).dot(u - prev);
    prev = u;
  }
  return J;
}

void TrackingCost::addGradient(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> grad) const {
  Eigen::Vector2d prev = u_prev_;
  for (int k = 0; k < layout_.horizon; ++k) {
    const Eigen::Vector2d u = x.segment<2>(layout_.u(k, 0));
    const Eigen::Vector4d e = x.segment<4>(layout_.x(k + 1, 0)) - x_ref_;
    grad.segment<4>(layout_.x(k + 1, 0)) += 2.0 * Q(k).cwiseProduct(e);
    const Eigen::Vector2d du = 2.0 * w_.R2.cwiseProduct(u - prev);
    grad.segment<2>(layout_.u(k, 0)) += 2.0 * w_.R1.cwiseProduct(u) + du;
    if (k > 0) grad.segment<2>(layout_.u(k - 1, 0)) -= du;
    prev = u;
  }
}

void TrackingCost::hessianStructure(std::vector<SparseEntry>& out) const {
  for (int k = 0; k < layout_.horizon; ++k) {
    for (int j = 0; j < 2; ++j) {
      out.push_back({layout_.u(k, j), layout_.u(k, j)});
      if (k > 0) out.push_back(lowerEntry(layout_.u(k, j), layout_.u(k - 1, j)));
    }
    for (int j = 0; j < 4; ++j) out.push_back({layout_.x(k + 1, j), layout_.x(k + 1, j)});
  }
}

void TrackingCost::hessianValues(const Eigen::VectorXd&, double s, double* v) const {
  int n = 0;
  for (int k = 0; k < layout_.horizon; ++k) {
    // u(k) appears in its own rate term and, except at the end, in the next step's.
    const double next = k + 1 < layout_.horizon ? 1.0 : 0.0;
    for (int j = 0; j < 2; ++j) {
      v[n++] = s * 2.0 * (w_.R1[j] + w_.R2[j] * (1.0 + next));
      if (k > 0) v[n++] = -s * 2.0 * w_.R2[j];
    }
    for (int j = 0; j < 4; ++j) v[n++] = s * 2.0 * Q(k)[j];
  }
}

double L1PenaltyCost::value(const Eigen::VectorXd& x) const {
  return rho_ * x.segment(layout_.slack(0, 1), layout_.obstacles * layout_.horizon).sum();
}

void L1PenaltyCost::addGradient(const Eigen::VectorXd&, Eigen::Ref<Eigen::VectorXd> grad) const {
  grad.segment(layout_.slack(0, 1), layout_.obstacles * layout_.horizon).array() += rho_;
}

}  // namespace drcmpc
