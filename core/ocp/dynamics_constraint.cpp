#include "core/ocp/dynamics_constraint.h"

namespace drcmpc {
namespace {
// Structurally non-zero entries of df/dx beyond the identity (row, col).
constexpr int kStateJac[][2] = {{kPx, kTheta}, {kPx, kV}, {kPy, kTheta}, {kPy, kV}, {kTheta, kV}};
// Non-zero lower-triangle entries of d2f/d[x;u]2 (indices into [x; u], 6 entries).
constexpr int kHess[][2] = {
    {kTheta, kTheta}, {kV, kTheta}, {4 + kSteer, kV}, {4 + kSteer, 4 + kSteer}};
}  // namespace

void DynamicsConstraint::values(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> g) const {
  for (int k = 0; k < layout_.horizon; ++k)
    g.segment<4>(4 * k) = x.segment<4>(layout_.x(k + 1, 0)) -
                          model_.step(stateAt(x, k), x.segment<2>(layout_.u(k, 0)));
}

void DynamicsConstraint::jacobianStructure(std::vector<SparseEntry>& out) const {
  for (int k = 0; k < layout_.horizon; ++k) {
    const int r = 4 * k;
    for (int c = 0; c < 4; ++c) out.push_back({r + c, layout_.x(k + 1, c)});
    out.push_back({r + kTheta, layout_.u(k, kSteer)});
    out.push_back({r + kV, layout_.u(k, kAccel)});
    if (k == 0) continue;
    for (int c = 0; c < 4; ++c) out.push_back({r + c, layout_.x(k, c)});
    for (const auto& e : kStateJac) out.push_back({r + e[0], layout_.x(k, e[1])});
  }
}

void DynamicsConstraint::jacobianValues(const Eigen::VectorXd& x, double* v) const {
  int n = 0;
  for (int k = 0; k < layout_.horizon; ++k) {
    const auto J = model_.jacobian(stateAt(x, k), x.segment<2>(layout_.u(k, 0)));
    for (int c = 0; c < 4; ++c) v[n++] = 1.0;
    v[n++] = -J(kTheta, 4 + kSteer);
    v[n++] = -J(kV, 4 + kAccel);
    if (k == 0) continue;
    for (int c = 0; c < 4; ++c) v[n++] = -J(c, c);
    for (const auto& e : kStateJac) v[n++] = -J(e[0], e[1]);
  }
}

void DynamicsConstraint::hessianStructure(std::vector<SparseEntry>& out) const {
  for (int k = 0; k < layout_.horizon; ++k)
    for (const auto& e : kHess) {
      if (k == 0 && (e[0] < 4 || e[1] < 4)) continue;  // x(0) is fixed
      out.push_back(lowerEntry(varOf(k, e[0]), varOf(k, e[1])));
    }
}

void DynamicsConstraint::hessianValues(const Eigen::VectorXd& x,
                                       const Eigen::Ref<const Eigen::VectorXd>& lambda,
                                       double* v) const {
  int n = 0;
  for (int k = 0; k < layout_.horizon; ++k) {
    const auto H = model_.weightedHessian(stateAt(x, k), x.segment<2>(layout_.u(k, 0)),
                                          lambda.segment<4>(4 * k));
    for (const auto& e : kHess) {
      if (k == 0 && (e[0] < 4 || e[1] < 4)) continue;
      v[n++] = -H(e[0], e[1]);
    }
  }
}

}  // namespace drcmpc
