#include "core/risk/dr_condensed_constraint.h"

#include <algorithm>
#include <limits>
#include <stdexcept>

#include "core/ocp/safety_constraint.h"
#include "core/predict/rbf_kernel.h"
#include "core/risk/sample_losses.h"

namespace drcmpc {
namespace {

// The inner problem's cone needs a positive radius. A smaller one is raised to this: B grows with
// epsilon, so that only tightens the constraint, by at most kMinEpsilon ||w|| / alpha.
constexpr double kMinEpsilon = 1e-6;

}  // namespace

DrCondensedConstraint::DrCondensedConstraint(const OcpLayout& layout, int obstacle,
                                             const CkmePredictor& predictor)
    : layout_(layout),
      obstacle_(obstacle),
      predictor_(predictor),
      steps_(static_cast<size_t>(layout.horizon)) {
  const FittedCkme& ckme = predictor_.ckme();
  for (int i = 1; i <= layout_.horizon; ++i) {
    Step& s = steps_[static_cast<size_t>(i - 1)];
    s.certificate.setFeatures(ckme.dr(i).phi);
    s.centre = BallCentre(ckme.step(i), ckme.hasVirtualSample(), ckme.dr(i).phi);
  }
}

void DrCondensedConstraint::setCentre(DrCentre centre) {
  centre_ = centre;
  resetWarmStart();
}

void DrCondensedConstraint::setParameters(double d_safe, double alpha,
                                          const Eigen::VectorXd& epsilon_per_step, double gap) {
  if (epsilon_per_step.size() != layout_.horizon)
    throw std::invalid_argument("DrCondensedConstraint: one epsilon per step expected");
  d_safe_ = d_safe;
  alpha_ = alpha;
  gap_ = gap;
  for (int i = 1; i <= layout_.horizon; ++i) {
    Step& s = steps_[static_cast<size_t>(i - 1)];
    s.epsilon = std::max(epsilon_per_step[i - 1], kMinEpsilon);
    s.certificate.setParameters(s.epsilon + s.support.margin, alpha, gap);
    s.solved = s.has_derivatives = false;
    s.at.resize(0);
  }
}

void DrCondensedConstraint::setSupport(const std::vector<std::vector<SupportCell>>& cells,
                                       const SupportGridOptions& options,
                                       const EmbeddingFeatureOptions& features) {
  if (static_cast<int>(cells.size()) != layout_.horizon)
    throw std::invalid_argument("DrCondensedConstraint: one list of support cells per step");
  const FittedCkme& ckme = predictor_.ckme();
  for (int i = 1; i <= layout_.horizon; ++i) {
    Step& s = steps_[static_cast<size_t>(i - 1)];
    Support& sup = s.support;
    sup.cells = cells[static_cast<size_t>(i - 1)];
    const DrStepData& dr = ckme.dr(i);
    if (sup.cells.empty()) {
      sup.phi.resize(0, 0);
      sup.margin = 0.0;
      s.certificate.setFeatures(dr.phi);
      s.centre = BallCentre(ckme.step(i), ckme.hasVirtualSample(), dr.phi);
    } else {
      // Features over the samples and the cells' centres, relative to the step's base point as
      // the samples are.
      const int m = static_cast<int>(dr.Y.rows()), g = static_cast<int>(sup.cells.size());
      Eigen::MatrixXd points(m + g, 2);
      points.topRows(m) = dr.Y;
      double rho = 0.0;
      for (int k = 0; k < g; ++k) {
        points.row(m + k) =
            (sup.cells[static_cast<size_t>(k)].centre - predictor_.base(i)).transpose();
        rho = std::max(rho, sup.cells[static_cast<size_t>(k)].half.norm());
      }
      const double length = ckme.model().steps[static_cast<size_t>(i - 1)].output_length_scale;
      sup.phi = embeddingFeatures(RbfKernel(length).gram(points), features);
      s.centre = BallCentre(ckme.step(i), ckme.hasVirtualSample(), sup.phi);
      sup.margin = options.margin ? discretisationMargin(rho, length) : 0.0;
      sup.cell_losses = options.cell_losses;
      s.certificate.setFeatures(sup.phi);
    }
    s.certificate.resetWarmStart();
    if (s.epsilon > 0) s.certificate.setParameters(s.epsilon + sup.margin, alpha_, gap_);
    s.solved = s.has_derivatives = false;
    s.at.resize(0);
  }
}

void DrCondensedConstraint::clearSupport() {
  setSupport(std::vector<std::vector<SupportCell>>(static_cast<size_t>(layout_.horizon)), {}, {});
}

double DrCondensedConstraint::supportLoss(const Support& sup, int k, const Eigen::Vector2d& p,
                                          Eigen::Vector2d* gradient,
                                          Eigen::Vector2d* hessian_diagonal) const {
  SupportCell cell = sup.cells[static_cast<size_t>(k)];
  // A point of the finite support is a cell of zero size.
  if (!sup.cell_losses) cell.half.setZero();
  return cellLoss(p, cell, d_safe_, gradient, hessian_diagonal);
}

const std::vector<SupportCell>& DrCondensedConstraint::supportCells(int i) const {
  return steps_[static_cast<size_t>(i - 1)].support.cells;
}

double DrCondensedConstraint::supportMargin(int i) const {
  return steps_[static_cast<size_t>(i - 1)].support.margin;
}

void DrCondensedConstraint::extendCertifiedInput(int i, const Eigen::Vector2d& position,
                                                 CertifiedBoundInput& in) const {
  const Support& sup = steps_[static_cast<size_t>(i - 1)].support;
  if (sup.cells.empty()) return;
  const Eigen::Index m = in.c.size(), g = static_cast<Eigen::Index>(sup.cells.size());
  in.c.conservativeResize(m + g);
  in.beta.conservativeResize(m + g);
  for (Eigen::Index k = 0; k < g; ++k) {
    in.c[m + k] = supportLoss(sup, k, position);
    in.beta[m + k] = 0.0;
  }
  in.phi = sup.phi;
  in.epsilon += sup.margin;
}

void DrCondensedConstraint::resetWarmStart() {
  for (Step& s : steps_) {
    s.certificate.resetWarmStart();
    s.solved = s.has_derivatives = false;
    s.at.resize(0);
  }
}

int DrCondensedConstraint::takeInnerSteps() const {
  const int n = inner_steps_;
  inner_steps_ = 0;
  return n;
}

std::vector<int> DrCondensedConstraint::blockIndices(int i) const {
  std::vector<int> idx;
  for (int k = 1; k <= i; ++k) {
    idx.push_back(layout_.x(k, kPx));
    idx.push_back(layout_.x(k, kPy));
  }
  return idx;
}

bool DrCondensedConstraint::evaluate(int i, const Eigen::VectorXd& x, bool with_derivatives) const {
  Step& s = steps_[static_cast<size_t>(i - 1)];
  stackPlan(layout_, x, i, plan_);
  const bool same_point = s.at.size() == plan_.size() && s.at == plan_;
  if (same_point && (!s.solved || !with_derivatives || s.has_derivatives)) return s.solved;

  const DrStepData& dr = predictor_.ckme().dr(i);
  const CkmeStep& st = predictor_.ckme().step(i);
  const Support& sup = s.support;
  const int m = static_cast<int>(dr.Y.rows()), g = static_cast<int>(sup.cells.size());
  const int np = 2 * (i - 1);
  const Eigen::Vector2d p = plan_.tail<2>();
  const Eigen::Vector2d base = predictor_.base(i);
  // The context depends on p(1..i-1) only.
  predictor_.context(i, plan_.head(np), context_);
  st.kernelVector(context_, kernel_);
  if (!same_point) {
    losses_.resize(m + g);
    sampleLosses(p, base, dr.Y, d_safe_, losses_.head(m));
    for (int k = 0; k < g; ++k) losses_[m + k] = supportLoss(sup, k, p);
    // b = e + M^T k at this context (constant maps under the embedding centre, the projection's
    // local affine maps under the distribution centre): s.centre keeps M for the derivatives.
    s.centre.evaluate(centre_, kernel_);
    weights_ = s.centre.b();
    s.at = plan_;
    s.has_derivatives = false;
    s.solved = s.certificate.solve(losses_, weights_);
    inner_steps_ += s.certificate.newtonSteps();
  }
  if (!s.solved || !with_derivatives) return s.solved;
  const Eigen::MatrixXd& M = s.centre.M();

  // theta(x) = (c, b) over x = [p(1..i-1), p(i)]: c depends on p(i), b on the context.
  const int nx = 2 * i;
  loss_jacobian_.setZero(m + g, nx);
  sampleLossGradients(p, base, dr.Y, loss_jacobian_.block(0, nx - 2, m, 2));
  cell_hessian_.resize(2, g);
  for (int k = 0; k < g; ++k) {
    Eigen::Vector2d grad, hdiag;
    supportLoss(sup, k, p, &grad, &hdiag);
    loss_jacobian_.row(m + k).tail<2>() = grad.transpose();
    cell_hessian_.col(k) = hdiag;
  }
  weights_jacobian_.setZero(M.cols(), nx);
  if (np > 0) {
    st.inputKernel().jacobian(st.contexts(), context_, kernel_, kernel_jacobian_);
    weights_jacobian_.leftCols(np).noalias() = M.transpose() * kernel_jacobian_.middleCols(2, np);
  }
  s.certificate.chain(loss_jacobian_, weights_jacobian_, s.grad, s.hess);
  // Second derivatives of theta itself: d2c_j/dp(i)2 = -2 I for the samples, the cells'
  // piecewise-constant diagonal for the cells, and sum_q (dG/db_q) d2b_q is the Hessian of
  // k(z)^T (M dG/db) in the context.
  const Eigen::VectorXd& gc = s.certificate.gradientC();
  s.hess.bottomRightCorner<2, 2>().diagonal().array() -= 2.0 * gc.head(m).sum();
  if (g > 0) s.hess.bottomRightCorner<2, 2>().diagonal() += cell_hessian_ * gc.tail(g);
  if (np > 0) {
    const Eigen::VectorXd coefficients = M * s.certificate.gradientB();
    st.inputKernel().weightedHessian(st.contexts(), context_, kernel_, coefficients,
                                     kernel_hessian_);
    s.hess.topLeftCorner(np, np) += kernel_hessian_.block(2, 2, np, np);
  }
  s.has_derivatives = true;
  return true;
}

void DrCondensedConstraint::bounds(Eigen::Ref<Eigen::VectorXd> lo,
                                   Eigen::Ref<Eigen::VectorXd> hi) const {
  lo.setConstant(-std::numeric_limits<double>::infinity());
  hi.setZero();
}

void DrCondensedConstraint::values(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> g) const {
  for (int i = 1; i <= layout_.horizon; ++i) {
    const Step& s = steps_[static_cast<size_t>(i - 1)];
    g[i - 1] =
        evaluate(i, x, false) ? s.certificate.value() : std::numeric_limits<double>::quiet_NaN();
    if (layout_.soft) g[i - 1] -= x[layout_.slack(obstacle_, i)];
  }
}

void DrCondensedConstraint::jacobianStructure(std::vector<SparseEntry>& out) const {
  for (int i = 1; i <= layout_.horizon; ++i) {
    for (int v : blockIndices(i)) out.push_back({i - 1, v});
    if (layout_.soft) out.push_back({i - 1, layout_.slack(obstacle_, i)});
  }
}

void DrCondensedConstraint::jacobianValues(const Eigen::VectorXd& x, double* v) const {
  int n = 0;
  for (int i = 1; i <= layout_.horizon; ++i) {
    const Step& s = steps_[static_cast<size_t>(i - 1)];
    const bool ok = evaluate(i, x, true);
    for (int k = 0; k < 2 * i; ++k)
      v[n++] = ok ? s.grad[k] : std::numeric_limits<double>::quiet_NaN();
    if (layout_.soft) v[n++] = -1.0;
  }
}

void DrCondensedConstraint::hessianStructure(std::vector<SparseEntry>& out) const {
  for (int i = 1; i <= layout_.horizon; ++i) appendLowerBlock(blockIndices(i), out);
}

void DrCondensedConstraint::hessianValues(const Eigen::VectorXd& x,
                                          const Eigen::Ref<const Eigen::VectorXd>& lambda,
                                          double* v) const {
  int n = 0;
  for (int i = 1; i <= layout_.horizon; ++i) {
    const Step& s = steps_[static_cast<size_t>(i - 1)];
    if (evaluate(i, x, true)) {
      n += fillLowerBlock(lambda[i - 1] * s.hess, v + n);
    } else {
      const int entries = i * (2 * i + 1);  // lower triangle of a 2i x 2i block
      std::fill(v + n, v + n + entries, 0.0);
      n += entries;
    }
  }
}

}  // namespace drcmpc
