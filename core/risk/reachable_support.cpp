#include "core/risk/reachable_support.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace drcmpc {

std::vector<SupportCell> supportCells(const PositionBox& reachable,
                                      const Eigen::Vector2d& reference,
                                      const SupportGridOptions& opt) {
  if (!(opt.spacing > 0) || !std::isfinite(opt.spacing))
    throw std::invalid_argument("support grid: spacing must be finite and > 0");
  if (!(opt.window >= 0) || !std::isfinite(opt.window))
    throw std::invalid_argument("support grid: window must be finite and >= 0");
  const Eigen::Vector2d centre = reachable.nearest(reference);
  const Eigen::Vector2d lo = reachable.lo.cwiseMax((centre.array() - opt.window).matrix());
  const Eigen::Vector2d hi = reachable.hi.cwiseMin((centre.array() + opt.window).matrix());
  if ((hi.array() < lo.array()).any()) return {};
  int count[2];
  Eigen::Vector2d half;
  for (int d = 0; d < 2; ++d) {
    const double width = hi[d] - lo[d];
    count[d] = std::max(1, static_cast<int>(std::ceil(width / opt.spacing - 1e-12)));
    half[d] = 0.5 * width / count[d];
  }
  std::vector<SupportCell> cells;
  cells.reserve(static_cast<size_t>(count[0] * count[1]));
  for (int a = 0; a < count[0]; ++a)
    for (int b = 0; b < count[1]; ++b)
      cells.push_back(
          {Eigen::Vector2d(lo[0] + (2 * a + 1) * half[0], lo[1] + (2 * b + 1) * half[1]), half});
  return cells;
}

double cellLoss(const Eigen::Vector2d& p, const SupportCell& cell, double d_safe,
                Eigen::Vector2d* gradient, Eigen::Vector2d* hessian_diagonal) {
  // dist(p, box)^2 = sum_d max(0, |p_d - g_d| - h_d)^2.
  double dist2 = 0;
  for (int d = 0; d < 2; ++d) {
    const double r = p[d] - cell.centre[d], out = std::abs(r) - cell.half[d];
    const bool outside = out > 0;
    if (outside) dist2 += out * out;
    if (gradient) (*gradient)[d] = outside ? -2.0 * out * (r > 0 ? 1.0 : -1.0) : 0.0;
    if (hessian_diagonal) (*hessian_diagonal)[d] = outside ? -2.0 : 0.0;
  }
  return d_safe - dist2;
}

double discretisationMargin(double rho, double length_scale) {
  if (!(length_scale > 0)) throw std::invalid_argument("discretisationMargin: length scale > 0");
  // sqrt(2 - 2 exp(-x)) without cancellation for small x: 2 - 2 e^-x = -2 expm1(-x).
  return std::sqrt(
      std::max(0.0, -2.0 * std::expm1(-0.5 * rho * rho / (length_scale * length_scale))));
}

EmbeddingFeatureOptions supportFeatureOptions(const EmbeddingFeatureOptions& samples) {
  EmbeddingFeatureOptions f = samples;
  f.max_rank = std::max(f.max_rank, 20);
  return f;
}

}  // namespace drcmpc
