#pragma once
// Support points of the DR certificate on an obstacle's reachable set (docs/robustness.md).
//
// With the samples alone as support, the worst case in the MMD ball can only move probability
// between the samples. Here the support also holds a grid of cells covering the part of the
// reachable box R_i (core/predict/reachable_set.h) within a window around the point of R_i
// nearest to the ego's planned position. Each cell is a box with centre g and half-widths h; the
// certificate's row for it uses the largest loss over the cell,
//
//   cbar_g(p) = d_safe - dist(p, cell_g)^2      (C^1 in p, with a piecewise-constant Hessian),
//
// and the ball's radius grows by the cell's largest kernel distance to its centre,
//
//   kappa = max over cells of sqrt(2 - 2 k(rho)),  rho = |h| (the half-diagonal).
//
// Why that is conservative: move every distribution's mass in a cell to the cell's centre. The
// moved distribution Q' is within kappa of Q in MMD (||mu_Q - mu_Q'|| <= E ||phi(zeta) -
// phi(T zeta)|| <= kappa), so it lies in the ball of radius epsilon + kappa; and its loss at g,
// cbar_g, is at least the loss anywhere in the cell, so CVaR_Q(c) <= CVaR_Q'(cbar). The
// certificate over the finite support at radius epsilon + kappa therefore bounds the worst CVaR
// over every distribution on the samples and the covered part of R_i at radius epsilon. (The
// same margin, written on the dual side: between grid points an RKHS function moves by at most
// ||f||_H sqrt(2 - 2 k(x, g)).)
#include <Eigen/Dense>
#include <vector>

#include "core/predict/reachable_set.h"
#include "core/risk/embedding_features.h"

namespace drcmpc {

struct SupportCell {
  Eigen::Vector2d centre, half;  // [m]
};

struct SupportGridOptions {
  double spacing = 0.25;  // [m] the largest cell side
  double window = 0.5;    // [m] half-size of the window around the nearest point of R_i
  // Each support point carries the largest loss over its cell (cbar), so that a plan whose
  // certificate holds at a large radius keeps sqrt(d_safe) from the whole covered part of R_i,
  // not only from the cells' centres. false: the centres' own losses.
  bool cell_losses = true;
  // Add the discretisation margin kappa to the radius, which with cell_losses covers every
  // distribution on the cells' continuum (above). kappa is small only for cells much smaller
  // than the output kernel's length scale; with the default model's 0.05 m at later steps it is
  // near its maximum sqrt 2 for any practical grid, and the ball then holds every distribution
  // on the support whatever epsilon is. Off by default: the ambiguity set is then the
  // distributions on the finite support (samples and cells), on which the certificate is exact.
  bool margin = false;
};

// The cells tiling R_i intersected with the window of half-size options.window around the
// point of R_i nearest to `reference`. Every point of that intersection lies in a cell; none is
// empty unless the intersection is (a degenerate side gets one cell of zero width).
std::vector<SupportCell> supportCells(const PositionBox& reachable,
                                      const Eigen::Vector2d& reference,
                                      const SupportGridOptions& options);

// cbar(p) = d_safe - dist(p, cell)^2, with its gradient and the diagonal of its Hessian in p.
double cellLoss(const Eigen::Vector2d& p, const SupportCell& cell, double d_safe,
                Eigen::Vector2d* gradient = nullptr, Eigen::Vector2d* hessian_diagonal = nullptr);

// The feature options on a support of samples plus cells, from the samples' own: more support
// points need more of the output kernel's eigen-directions for f to follow the loss over them,
// so the rank is at least 20; the cap bounds the inner problem's size (rank + 3 variables).
EmbeddingFeatureOptions supportFeatureOptions(const EmbeddingFeatureOptions& samples);

// kappa for cells of half-diagonal rho under the RBF kernel of length scale `length_scale`.
double discretisationMargin(double rho, double length_scale);

}  // namespace drcmpc
