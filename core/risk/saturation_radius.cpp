#include "core/risk/saturation_radius.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/risk/simplex_distance.h"

namespace drcmpc {
namespace {

// Projection of v onto { x >= 0, sum x = s } for s > 0.
Eigen::VectorXd projectOntoScaledSimplex(const Eigen::VectorXd& v, double s) {
  return s * projectOntoSimplex(v / s);
}

// Projection onto { w in simplex : sum over `top` of w >= alpha } (header).
Eigen::VectorXd projectOntoTail(const Eigen::VectorXd& v, const Eigen::Array<bool, -1, 1>& top,
                                double alpha) {
  Eigen::VectorXd w = projectOntoSimplex(v);
  double mass = 0.0;
  for (Eigen::Index j = 0; j < w.size(); ++j)
    if (top[j]) mass += w[j];
  if (mass >= alpha) return w;
  const Eigen::Index n_top = top.count(), n_rest = v.size() - n_top;
  Eigen::VectorXd vt(n_top), vr(n_rest);
  for (Eigen::Index j = 0, a = 0, b = 0; j < v.size(); ++j) (top[j] ? vt[a++] : vr[b++]) = v[j];
  const Eigen::VectorXd wt = projectOntoScaledSimplex(vt, alpha);
  const Eigen::VectorXd wr =
      n_rest > 0 && alpha < 1.0 ? projectOntoScaledSimplex(vr, 1.0 - alpha) : Eigen::VectorXd();
  for (Eigen::Index j = 0, a = 0, b = 0; j < v.size(); ++j)
    w[j] = top[j] ? wt[a++] : (wr.size() ? wr[b++] : 0.0);
  return w;
}

}  // namespace

SaturationRadius saturationRadius(const Eigen::MatrixXd& phi, const Eigen::VectorXd& centre,
                                  const Eigen::VectorXd& losses, double alpha, int max_iterations,
                                  double tolerance) {
  const Eigen::Index m = phi.rows();
  if (centre.size() != m || losses.size() != m || m == 0)
    throw std::invalid_argument("saturationRadius: one centre weight and one loss per feature row");
  if (!(alpha > 0.0 && alpha <= 1.0))
    throw std::invalid_argument("saturationRadius: alpha must be in (0, 1]");
  const double top_loss = losses.maxCoeff();
  // Ties within rounding share the largest loss.
  const double tie = 1e-12 * std::max(1.0, std::abs(top_loss));
  const Eigen::Array<bool, -1, 1> top = losses.array() >= top_loss - tie;

  SaturationRadius out;
  const Eigen::VectorXd w = nearestInMmd(
      phi, centre, [&](const Eigen::VectorXd& v) { return projectOntoTail(v, top, alpha); },
      max_iterations, tolerance, &out.iterations);
  out.w = w;
  out.radius = (phi.transpose() * (w - centre)).norm();
  return out;
}

}  // namespace drcmpc
