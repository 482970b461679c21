#include "core/risk/dr_cvar_constraint.h"

#include <cmath>
#include <limits>

#include "core/ocp/safety_constraint.h"
#include "core/risk/sample_losses.h"

namespace drcmpc {

DrCvarConstraint::DrCvarConstraint(const OcpLayout& layout, int obstacle,
                                   const CkmePredictor& predictor)
    : layout_(layout),
      obstacle_(obstacle),
      pred_(predictor),
      eps_(Eigen::VectorXd::Zero(layout.horizon)) {
  const FittedCkme& ckme = pred_.ckme();
  for (int i = 1; i <= layout_.horizon; ++i) {
    step_row_.push_back(rows_);
    rows_ += 2 * samples(i) + 1;
    centres_.emplace_back(ckme.step(i), ckme.hasVirtualSample(), ckme.dr(i).phi);
  }
}

void DrCvarConstraint::bounds(Eigen::Ref<Eigen::VectorXd> lo,
                              Eigen::Ref<Eigen::VectorXd> hi) const {
  lo.setConstant(-std::numeric_limits<double>::infinity());
  hi.setZero();
  for (int i = 1; i <= layout_.horizon; ++i)
    hi.segment(rowOfStep(i) + 1, samples(i)).setConstant(-squared_safe_distance_);
}

void DrCvarConstraint::values(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> g) const {
  for (int i = 1; i <= layout_.horizon; ++i) {
    const DrStepData& dr = pred_.ckme().dr(i);
    const int m = samples(i), r = static_cast<int>(dr.phi.cols()), row = rowOfStep(i);
    const auto w = x.segment(layout_.drW(obstacle_, i, 0), r);
    const double t = x[layout_.drT(obstacle_, i)], g0 = x[layout_.drG0(obstacle_, i)];
    const double norm = std::sqrt(w.squaredNorm() + kEta * kEta);
    stackPlan(layout_, x, i - 1, plan_);
    pred_.context(i, plan_, z_);
    pred_.ckme().step(i).kernelVector(z_, k_);
    const BallCentre& centre = centres_[static_cast<size_t>(i - 1)];
    centre.evaluate(centre_, k_);
    g[row] = g0 + centre.b().dot(w) + eps_[i - 1] * norm - alpha_ * t;
    if (layout_.soft) g[row] -= x[layout_.slack(obstacle_, i)];
    // The losses without d_safe, which the (B) rows keep in their bounds.
    losses_.resize(m);
    sampleLosses(x.segment<2>(layout_.x(i, kPx)), pred_.base(i), dr.Y, 0.0, losses_);
    for (int j = 0; j < m; ++j) {
      const double f = dr.phi.row(j).dot(w);
      g[row + 1 + j] = losses_[j] + t - g0 - f;
      g[row + 1 + m + j] = -g0 - f;
    }
  }
}

void DrCvarConstraint::jacobianStructure(std::vector<SparseEntry>& out) const {
  for (int i = 1; i <= layout_.horizon; ++i) {
    const int m = samples(i), r = static_cast<int>(pred_.ckme().dr(i).phi.cols());
    const int row = rowOfStep(i), W = layout_.drW(obstacle_, i, 0);
    const int T = layout_.drT(obstacle_, i), G0 = layout_.drG0(obstacle_, i);
    for (int k = 1; k < i; ++k) {
      out.push_back({row, layout_.x(k, kPx)});
      out.push_back({row, layout_.x(k, kPy)});
    }
    for (int j = 0; j < r; ++j) out.push_back({row, W + j});
    out.push_back({row, T});
    out.push_back({row, G0});
    if (layout_.soft) out.push_back({row, layout_.slack(obstacle_, i)});
    for (int j = 0; j < m; ++j) {
      const int b = row + 1 + j;
      out.push_back({b, layout_.x(i, kPx)});
      out.push_back({b, layout_.x(i, kPy)});
      out.push_back({b, T});
      out.push_back({b, G0});
      for (int q = 0; q < r; ++q) out.push_back({b, W + q});
    }
    for (int j = 0; j < m; ++j) {
      const int c = row + 1 + m + j;
      out.push_back({c, G0});
      for (int q = 0; q < r; ++q) out.push_back({c, W + q});
    }
  }
}

void DrCvarConstraint::jacobianValues(const Eigen::VectorXd& x, double* v) const {
  int n = 0;
  for (int i = 1; i <= layout_.horizon; ++i) {
    const DrStepData& dr = pred_.ckme().dr(i);
    const CkmeStep& st = pred_.ckme().step(i);
    const int m = samples(i), r = static_cast<int>(dr.phi.cols());
    const auto w = x.segment(layout_.drW(obstacle_, i, 0), r);
    stackPlan(layout_, x, i - 1, plan_);
    pred_.context(i, plan_, z_);
    st.kernelVector(z_, k_);
    const BallCentre& centre = centres_[static_cast<size_t>(i - 1)];
    centre.evaluate(centre_, k_);
    // (A): d/dplan = G_plan^T M w, d/dw = b = e + M^T k
    if (i > 1) {
      st.inputKernel().jacobian(st.contexts(), z_, k_, G_);
      Mw_.noalias() = centre.M() * w;
      const Eigen::VectorXd d_plan = G_.middleCols(2, 2 * (i - 1)).transpose() * Mw_;
      for (Eigen::Index k = 0; k < d_plan.size(); ++k) v[n++] = d_plan[k];
    }
    const double norm = std::sqrt(w.squaredNorm() + kEta * kEta);
    const Eigen::VectorXd d_w = centre.b() + (eps_[i - 1] / norm) * w;
    for (int q = 0; q < r; ++q) v[n++] = d_w[q];
    v[n++] = -alpha_;
    v[n++] = 1.0;
    if (layout_.soft) v[n++] = -1.0;
    loss_gradients_.resize(m, 2);
    sampleLossGradients(x.segment<2>(layout_.x(i, kPx)), pred_.base(i), dr.Y, loss_gradients_);
    for (int j = 0; j < m; ++j) {
      v[n++] = loss_gradients_(j, 0);
      v[n++] = loss_gradients_(j, 1);
      v[n++] = 1.0;
      v[n++] = -1.0;
      for (int q = 0; q < r; ++q) v[n++] = -dr.phi(j, q);
    }
    for (int j = 0; j < m; ++j) {
      v[n++] = -1.0;
      for (int q = 0; q < r; ++q) v[n++] = -dr.phi(j, q);
    }
  }
}

void DrCvarConstraint::hessianStructure(std::vector<SparseEntry>& out) const {
  for (int i = 1; i <= layout_.horizon; ++i) {
    const int r = static_cast<int>(pred_.ckme().dr(i).phi.cols()), W = layout_.drW(obstacle_, i, 0);
    std::vector<int> plan_idx;
    for (int k = 1; k < i; ++k) {
      plan_idx.push_back(layout_.x(k, kPx));
      plan_idx.push_back(layout_.x(k, kPy));
    }
    appendLowerBlock(plan_idx, out);  // (A): plan x plan
    for (int a : plan_idx)
      for (int q = 0; q < r; ++q) out.push_back(lowerEntry(a, W + q));  // (A): plan x w
    out.push_back({layout_.x(i, kPx), layout_.x(i, kPx)});              // (B): -2 I on p(i)
    out.push_back({layout_.x(i, kPy), layout_.x(i, kPy)});
    std::vector<int> w_idx;
    for (int q = 0; q < r; ++q) w_idx.push_back(W + q);
    appendLowerBlock(w_idx, out);  // (A): eps * Hessian of the smoothed norm
  }
}

void DrCvarConstraint::hessianValues(const Eigen::VectorXd& x,
                                     const Eigen::Ref<const Eigen::VectorXd>& lambda,
                                     double* v) const {
  int n = 0;
  for (int i = 1; i <= layout_.horizon; ++i) {
    const DrStepData& dr = pred_.ckme().dr(i);
    const CkmeStep& st = pred_.ckme().step(i);
    const int m = samples(i), r = static_cast<int>(dr.phi.cols()), row = rowOfStep(i);
    const double lA = lambda[row];
    const auto w = x.segment(layout_.drW(obstacle_, i, 0), r);
    if (i > 1) {
      const int np = 2 * (i - 1);
      stackPlan(layout_, x, i - 1, plan_);
      pred_.context(i, plan_, z_);
      st.kernelVector(z_, k_);
      // The centre is affine in k where its active set holds (ball_centre.h): b's second
      // derivatives in the plan are M^T's times k's.
      const BallCentre& centre = centres_[static_cast<size_t>(i - 1)];
      centre.evaluate(centre_, k_);
      Mw_.noalias() = centre.M() * w;
      st.inputKernel().weightedHessian(st.contexts(), z_, k_, Mw_, Hz_);
      n += fillLowerBlock(lA * Hz_.block(2, 2, np, np), v + n);
      st.inputKernel().jacobian(st.contexts(), z_, k_, G_);
      const Eigen::MatrixXd cross = lA * G_.middleCols(2, np).transpose() * centre.M();  // np x r
      for (int a = 0; a < np; ++a)
        for (int q = 0; q < r; ++q) v[n++] = cross(a, q);
    }
    const double lB = lambda.segment(row + 1, m).sum();
    v[n++] = -2.0 * lB;
    v[n++] = -2.0 * lB;
    // d2/dw2 sqrt(||w||^2 + eta^2) = (I - w w^T / rho^2) / rho
    const double rho = std::sqrt(w.squaredNorm() + kEta * kEta), c = lA * eps_[i - 1] / rho;
    for (int a = 0; a < r; ++a)
      for (int b = 0; b <= a; ++b) v[n++] = c * ((a == b ? 1.0 : 0.0) - w[a] * w[b] / (rho * rho));
  }
}

void DrCvarConstraint::initialGuess(Eigen::VectorXd& x) const {
  for (int i = 1; i <= layout_.horizon; ++i) {
    const DrStepData& dr = pred_.ckme().dr(i);
    const int r = static_cast<int>(dr.phi.cols());
    // The sample positions as absolute points, not sampleLosses' p - base - Y_j: the two round
    // differently, and this start's last bit decides a fragile lifted instance (4 obstacles, one
    // on the ego: solved_soft from this start, both rungs at their iteration cap from the other).
    const Eigen::MatrixXd ph = dr.Y.rowwise() + pred_.base(i).transpose();
    const Eigen::Vector2d p = x.segment<2>(layout_.x(i, kPx));
    double cmax = -std::numeric_limits<double>::infinity();
    for (Eigen::Index j = 0; j < ph.rows(); ++j)
      cmax = std::max(cmax, squared_safe_distance_ - (p - ph.row(j).transpose()).squaredNorm());
    // With w = 0 the rows need max(cmax + t, 0) <= g0 <= alpha t - eps eta: choose t in the
    // middle of that interval when it exists (a strictly feasible start), else t = 0.
    const double t_lo = eps_[i - 1] * kEta / alpha_;
    const double t_hi = cmax < 0.0 ? -cmax / (1.0 - alpha_) : -1.0;
    const double t = t_hi > t_lo ? 0.5 * (t_lo + t_hi) : 0.0;
    x.segment(layout_.drW(obstacle_, i, 0), r).setZero();
    x[layout_.drT(obstacle_, i)] = t;
    x[layout_.drG0(obstacle_, i)] =
        std::max(cmax + t, 0.0) + (t_hi > t_lo ? 0.25 * alpha_ * (t_hi - t_lo) : 0.1);
  }
}

}  // namespace drcmpc
