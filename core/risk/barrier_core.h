#pragma once
// The pieces of the log-barrier method that the exact certified bound (certified_bound.cpp,
// primal-dual path following to a duality certificate) and the smoothed certificate
// (smoothed_certificate.cpp, a fixed barrier parameter and implicit derivatives) share. Both
// solve the cone program of core/risk/certified_bound.h,
//
//   min over (t, g0, w, s) of  -t + (g0 + b^T w + eps s) / alpha
//   s.t.  sa_j = g0 + Phi_j w - t - c_j >= 0,   se_j = g0 + Phi_j w >= 0   (j = 1..m),
//         cone_slack = s^2 - ||w||^2 > 0, s > 0,
//
// with the barrier -sum_j log sa_j - sum_j log se_j - log cone_slack, and one set of names:
// sa, se the two linear rows' slacks, s the cone's bound on ||w||, cone_slack its slack, and
// d* their changes along a Newton direction.
#include <Eigen/Dense>
#include <cmath>
#include <limits>

namespace drcmpc {

// Newton's method works on y = Q^T (g0, w), where the first `rank` columns of the orthogonal Q
// span the row space of G = [1 Phi] (m x (r + 1)). Directions in its null space (there is always
// one when Phi is square: the constant function is then in its span) leave every linear slack
// unchanged and are curved only by the cone barrier; in y coordinates the ~1/slack^2 curvature of
// the nearly active rows never mixes with them.
class RowSpaceBasis {
 public:
  using Mat = Eigen::MatrixXd;
  // G^T = [1 Phi]^T, its column-pivoted QR, Q and rank, and kmat = G Q[:, :rank]. Keeps its
  // buffers between calls of one size.
  void compute(const Mat& phi);
  const Mat& gt() const { return gt_; }  // (r + 1) x m
  const Eigen::ColPivHouseholderQR<Mat>& qr() const { return qr_; }
  const Mat& q() const { return q_; }        // (r + 1) x (r + 1)
  const Mat& kmat() const { return kmat_; }  // m x rank
  int rank() const { return rank_; }

 private:
  Mat gt_, q_, kmat_;
  Eigen::ColPivHouseholderQR<Mat> qr_;
  Eigen::VectorXd work_;
  int rank_ = 0;
};

// The largest step h along a direction that keeps the cone strictly feasible: the smallest
// positive root of cone_slack(h) = cone_slack + 2 p1 h + p2 h^2 (computed without cancellation),
// and s + h ds > 0. Infinity when the direction never leaves the cone.
inline double coneStepLimit(double cone_slack, double p1, double p2, double s, double ds) {
  double hi = std::numeric_limits<double>::infinity();
  const double disc = p1 * p1 - p2 * cone_slack;
  if (disc >= 0) {
    const double sq = std::sqrt(disc);
    const double qq = p1 >= 0 ? -(p1 + sq) : -(p1 - sq);
    if (qq != 0)
      for (const double root : {qq / p2, cone_slack / qq})
        if (root > 0) hi = std::min(hi, root);
  }
  if (ds < 0) hi = std::min(hi, s / -ds);
  return hi;
}

// The barrier function along the line x + h d, for the exact line search: with the objective's
// slope along d, the linear slacks sa + h dsa, se + h dse and, when `cone`, the cone slack
// cone_slack + 2 p1 h + p2 h^2, its first (g) and second (curvature) derivatives in h.
struct BarrierLine {
  BarrierLine(double slope, const Eigen::VectorXd& sa, const Eigen::VectorXd& dsa,
              const Eigen::VectorXd& se, const Eigen::VectorXd& dse, bool cone, double cone_slack,
              double p1, double p2)
      : slope(slope),
        sa(sa),
        dsa(dsa),
        se(se),
        dse(dse),
        cone(cone),
        cone_slack(cone_slack),
        p1(p1),
        p2(p2) {}
  double slope;
  const Eigen::VectorXd &sa, &dsa, &se, &dse;
  bool cone;
  double cone_slack, p1, p2;

  void derivatives(double h, double& g, double& curvature) const {
    g = slope;
    curvature = 0;
    for (Eigen::Index j = 0; j < sa.size(); ++j) {
      const double ra = dsa(j) / (sa(j) + h * dsa(j));
      const double re = dse(j) / (se(j) + h * dse(j));
      g -= ra + re;
      curvature += ra * ra + re * re;
    }
    if (cone) {
      const double q = cone_slack + h * (2 * p1 + h * p2), dq = 2 * (p1 + h * p2);
      g -= dq / q;
      curvature += (dq * dq - 2 * p2 * q) / (q * q);
    }
  }
};

// Exact minimisation along the line by safeguarded Newton in the step length, within (0, hi):
// the restriction of a self-concordant function to a line is self-concordant, so a handful of
// O(m) iterations give the minimiser (usually a step far longer than the damped
// 1 / (1 + lambda)), and it needs no logarithms. Stops once g^2 <= decrement2 * curvature or
// after max_iterations; starts from h.
inline double minimiseAlongLine(const BarrierLine& line, double h, double hi, int max_iterations,
                                double decrement2) {
  double lo = 0;
  for (int it = 0; it < max_iterations; ++it) {
    double g, curvature;
    line.derivatives(h, g, curvature);
    if (g < 0)
      lo = h;
    else
      hi = h;
    if (g * g <= decrement2 * curvature) break;
    double next = h - g / curvature;
    if (!(next > lo && next < hi)) next = lo + 0.5 * (hi - lo);
    h = next;
  }
  return h;
}

// Every distribution's CVaR of the losses is at least min_j c_j, so a feasible point whose
// objective is below it proves the dual empty (the MMD ball holds no distribution, B = -inf).
// `magnitude` scales the margin that absorbs rounding in evaluating the objective.
inline bool provesEmptyDual(double objective, double c_min, double magnitude) {
  return objective < c_min - 1e-9 * magnitude;
}

// The cone's centre for w: argmin_s k s - log(s^2 - ||w||^2) with k = eps / (alpha mu) (mu the
// barrier parameter), s = (1 + R) / k, R = sqrt(1 + k^2 ||w||^2); its slack
// s^2 - ||w||^2 = 2 (1 + R) / k^2 in closed form (no cancellation).
inline double coneCentre(double k, double w_squared_norm, double* cone_slack = nullptr) {
  const double r = std::sqrt(1 + k * k * w_squared_norm);
  if (cone_slack) *cone_slack = 2 * (1 + r) / (k * k);
  return (1 + r) / k;
}

}  // namespace drcmpc
