#include "core/ocp/safety_constraint.h"

#include <limits>

namespace drcmpc {

void stackPlan(const OcpLayout& L, const Eigen::VectorXd& x, int n, Eigen::VectorXd& plan) {
  plan.resize(2 * n);
  for (int k = 1; k <= n; ++k) plan.segment<2>(2 * (k - 1)) = x.segment<2>(L.x(k, kPx));
}

SafetyConstraint::SafetyConstraint(const OcpLayout& layout, int obstacle,
                                   const ObstaclePredictor& predictor)
    : layout_(layout), obstacle_(obstacle), pred_(predictor) {}

const Eigen::VectorXd& SafetyConstraint::plan(const Eigen::VectorXd& x, int i) const {
  stackPlan(layout_, x, pred_.dependence(i), plan_);
  return plan_;
}

std::vector<int> SafetyConstraint::blockIndices(int i) const {
  std::vector<int> idx;
  for (int k = 1; k <= pred_.dependence(i); ++k) {
    idx.push_back(layout_.x(k, kPx));
    idx.push_back(layout_.x(k, kPy));
  }
  idx.push_back(layout_.x(i, kPx));
  idx.push_back(layout_.x(i, kPy));
  return idx;
}

void SafetyConstraint::bounds(Eigen::Ref<Eigen::VectorXd> lo,
                              Eigen::Ref<Eigen::VectorXd> hi) const {
  lo.setConstant(-std::numeric_limits<double>::infinity());
  hi.setConstant(-squared_safe_distance_);
}

void SafetyConstraint::values(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> g) const {
  for (int i = 1; i <= layout_.horizon; ++i) {
    const Eigen::Vector2d q = pred_.mean(i, plan(x, i), nullptr);
    g[i - 1] = -(x.segment<2>(layout_.x(i, kPx)) - q).squaredNorm();
    if (layout_.soft) g[i - 1] -= x[layout_.slack(obstacle_, i)];
  }
}

void SafetyConstraint::jacobianStructure(std::vector<SparseEntry>& out) const {
  for (int i = 1; i <= layout_.horizon; ++i) {
    for (int v : blockIndices(i)) out.push_back({i - 1, v});
    if (layout_.soft) out.push_back({i - 1, layout_.slack(obstacle_, i)});
  }
}

void SafetyConstraint::jacobianValues(const Eigen::VectorXd& x, double* v) const {
  int n = 0;
  for (int i = 1; i <= layout_.horizon; ++i) {
    const Eigen::Vector2d r = x.segment<2>(layout_.x(i, kPx)) - pred_.mean(i, plan(x, i), &dq_);
    const Eigen::VectorXd d_plan = 2.0 * dq_.transpose() * r;  // d(-||r||^2)/dplan
    for (Eigen::Index k = 0; k < d_plan.size(); ++k) v[n++] = d_plan[k];
    v[n++] = -2.0 * r[0];
    v[n++] = -2.0 * r[1];
    if (layout_.soft) v[n++] = -1.0;
  }
}

void SafetyConstraint::hessianStructure(std::vector<SparseEntry>& out) const {
  for (int i = 1; i <= layout_.horizon; ++i) appendLowerBlock(blockIndices(i), out);
}

void SafetyConstraint::hessianValues(const Eigen::VectorXd& x,
                                     const Eigen::Ref<const Eigen::VectorXd>& lambda,
                                     double* v) const {
  int n = 0;
  for (int i = 1; i <= layout_.horizon; ++i) {
    const int np = 2 * pred_.dependence(i);
    const Eigen::VectorXd& p = plan(x, i);
    const Eigen::Vector2d r = x.segment<2>(layout_.x(i, kPx)) - pred_.mean(i, p, &dq_);
    // g = -r^T r with r = p(i) - q(plan):  d2g = -2 Jr^T Jr + 2 sum_m r_m d2q_m
    Jr_.resize(2, np + 2);
    Jr_.leftCols(np) = -dq_;
    Jr_.rightCols<2>().setIdentity();
    H_.noalias() = -2.0 * Jr_.transpose() * Jr_;
    if (np > 0) {
      pred_.meanHessian(i, p, r, Hq_);
      H_.topLeftCorner(np, np) += 2.0 * Hq_;
    }
    H_ *= lambda[i - 1];
    n += fillLowerBlock(H_, v + n);
  }
}

}  // namespace drcmpc
