#include "trainer/gp_length_scale.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "core/predict/rbf_kernel.h"

namespace drcmpc {
namespace {

constexpr double kMinusInf = -std::numeric_limits<double>::infinity();

void checkData(const Eigen::MatrixXd& Z, const Eigen::MatrixXd& Y) {
  if (Z.rows() != Y.rows())
    throw std::invalid_argument("GP length scale: Z has " + std::to_string(Z.rows()) +
                                " rows, Y has " + std::to_string(Y.rows()));
  if (Z.rows() < 2) throw std::invalid_argument("GP length scale: needs at least 2 rows");
  if (!Z.allFinite() || !Y.allFinite())
    throw std::invalid_argument("GP length scale: Z and Y must be finite");
}

Eigen::MatrixXd squaredDistances(const Eigen::MatrixXd& Z) {
  const Eigen::Index n = Z.rows();
  Eigen::MatrixXd D(n, n);
  for (Eigen::Index a = 0; a < n; ++a) {
    D(a, a) = 0.0;
    for (Eigen::Index b = 0; b < a; ++b) D(a, b) = D(b, a) = (Z.row(a) - Z.row(b)).squaredNorm();
  }
  return D;
}

// The output columns that are not identically zero.
Eigen::MatrixXd informativeColumns(const Eigen::MatrixXd& Y) {
  std::vector<Eigen::Index> keep;
  for (Eigen::Index c = 0; c < Y.cols(); ++c)
    if (Y.col(c).squaredNorm() > 0.0) keep.push_back(c);
  Eigen::MatrixXd out(Y.rows(), static_cast<Eigen::Index>(keep.size()));
  for (size_t k = 0; k < keep.size(); ++k) out.col(static_cast<Eigen::Index>(k)) = Y.col(keep[k]);
  return out;
}

Eigen::MatrixXd rbfGram(const Eigen::MatrixXd& D, double length_scale) {
  return (-D.array() / (2.0 * length_scale * length_scale)).exp().matrix();
}

// L from q_c = y_c^T A^{-1} y_c and log|A| (header); -inf unless every q_c > 0.
double lmlValue(const Eigen::VectorXd& q, double log_det, double n, bool profile) {
  if ((q.array() <= 0.0).any()) return kMinusInf;
  const double C = static_cast<double>(q.size());
  const double log_2pi = std::log(2.0 * std::numbers::pi);
  if (profile)
    return -0.5 * n * (q.array() / n).log().sum() - 0.5 * C * log_det -
           0.5 * n * C * (1.0 + log_2pi);
  return -0.5 * q.sum() - 0.5 * C * log_det - 0.5 * n * C * log_2pi;
}

// L(l, g) for every g at one l: K = Q T Q^T once, then A = Q (T + g I) Q^T with T + g I = L D L^T
// (L unit lower bidiagonal, O(n)): log|A| = sum_k log d_k and, with u = L^{-1} Q^T y_c,
// q_c = sum_k u_k^2 / d_k.
class NoiseProfile {
 public:
  NoiseProfile(const Eigen::MatrixXd& K, const Eigen::MatrixXd& Y, bool profile)
      : tri_(K), diag_(tri_.diagonal()), sub_(tri_.subDiagonal()), profile_(profile) {
    Yq_ = tri_.matrixQ().adjoint() * Y;
  }

  double operator()(double log_g) const { return at(std::exp(log_g)); }

  double at(double g) const {
    const Eigen::Index n = diag_.size();
    Eigen::VectorXd q = Eigen::VectorXd::Zero(Yq_.cols());
    Eigen::RowVectorXd u = Yq_.row(0);
    double d = diag_[0] + g, log_det = 0.0;
    for (Eigen::Index k = 0;; ++k) {
      if (!(d > 0.0)) return kMinusInf;  // T + g I is not numerically positive definite
      log_det += std::log(d);
      q += (u.array().square() / d).matrix().transpose();
      if (k + 1 == n) break;
      const double l = sub_[k] / d;  // L(k+1, k)
      u = Yq_.row(k + 1) - l * u;
      d = diag_[k + 1] + g - l * sub_[k];
    }
    return lmlValue(q, log_det, static_cast<double>(n), profile_);
  }

 private:
  Eigen::Tridiagonalization<Eigen::MatrixXd> tri_;
  Eigen::VectorXd diag_, sub_;
  Eigen::MatrixXd Yq_;  // Q^T Y
  bool profile_;
};

struct Maximum1d {
  double x = 0.0;
  double value = kMinusInf;
  bool at_edge = false;
};

// max of f on [lo, hi]: a grid of `grid` points picks the basin, golden-section search in the
// cells next to the best grid point refines it to `tol`. Interior points replace the grid point
// only when they beat it, so the result is never worse than the grid's best.
template <typename F>
Maximum1d maximise1d(F&& f, double lo, double hi, int grid, double tol) {
  const double step = (hi - lo) / (grid - 1);
  Maximum1d best;
  int best_k = 0;
  for (int k = 0; k < grid; ++k) {
    const double v = f(lo + k * step);
    if (v > best.value) best.value = v, best_k = k;  // first maximum on ties: deterministic
  }
  if (best.value == kMinusInf) return best;
  best.x = lo + best_k * step;
  const double inv_phi = (std::sqrt(5.0) - 1.0) / 2.0;
  double a = lo + std::max(best_k - 1, 0) * step, c = lo + std::min(best_k + 1, grid - 1) * step;
  double x1 = c - inv_phi * (c - a), x2 = a + inv_phi * (c - a);
  double f1 = f(x1), f2 = f(x2);
  while (c - a > tol) {
    if (f1 >= f2) {
      c = x2, x2 = x1, f2 = f1;
      x1 = c - inv_phi * (c - a), f1 = f(x1);
    } else {
      a = x1, x1 = x2, f1 = f2;
      x2 = a + inv_phi * (c - a), f2 = f(x2);
    }
  }
  for (const auto& [x, v] : {std::pair{x1, f1}, std::pair{x2, f2}})
    if (v > best.value) best.value = v, best.x = x;
  best.at_edge = best.x - lo < tol || hi - best.x < tol;
  return best;
}

void requireValid(const GpLengthScaleOptions& opt) {
  std::string error;
  if (!opt.isValid(&error)) throw std::invalid_argument("GpLengthScaleOptions: " + error);
}

}  // namespace

const char* toString(LengthScaleMethod m) {
  return m == LengthScaleMethod::MarginalLikelihood ? "marginal_likelihood" : "median_heuristic";
}

bool GpLengthScaleOptions::isValid(std::string* error) const {
  auto fail = [&](const char* why) {
    if (error) *error = why;
    return false;
  };
  if (noise_ratio && (!(*noise_ratio > 0.0) || !std::isfinite(*noise_ratio)))
    return fail("noise_ratio must be a positive number (or empty: estimated)");
  if (!(min_noise_ratio > 0.0) || !(max_noise_ratio > min_noise_ratio) ||
      !std::isfinite(max_noise_ratio))
    return fail("min_noise_ratio and max_noise_ratio must satisfy 0 < min < max");
  if (!(span > 1.0) || !std::isfinite(span)) return fail("span must be a number > 1");
  if (grid_points < 3) return fail("grid_points must be at least 3");
  if (!(tolerance > 0.0)) return fail("tolerance must be positive");
  return true;
}

GpMarginalLikelihood gpLogMarginalLikelihood(const Eigen::MatrixXd& Z, const Eigen::MatrixXd& Y,
                                             double length_scale, double noise_ratio,
                                             const GpLengthScaleOptions& opt) {
  checkData(Z, Y);
  if (!(length_scale > 0.0) || !std::isfinite(length_scale))
    throw std::invalid_argument("GP length scale: l must be a positive number");
  if (!(noise_ratio > 0.0) || !std::isfinite(noise_ratio))
    throw std::invalid_argument("GP length scale: g must be a positive number");
  const Eigen::MatrixXd D = squaredDistances(Z), Yi = informativeColumns(Y);
  const double n = static_cast<double>(Z.rows()), C = static_cast<double>(Yi.cols());
  const Eigen::MatrixXd K = rbfGram(D, length_scale);
  Eigen::MatrixXd A = K;
  A.diagonal().array() += noise_ratio;
  const Eigen::LLT<Eigen::MatrixXd> llt(A);
  const auto not_pd = [&] {
    return std::invalid_argument(
        "GP length scale: K + g I is not positive definite at l = " + std::to_string(length_scale) +
        ", g = " + std::to_string(noise_ratio));
  };
  if (llt.info() != Eigen::Success) throw not_pd();
  const Eigen::MatrixXd alpha = llt.solve(Yi);
  const Eigen::VectorXd q = (Yi.array() * alpha.array()).colwise().sum().transpose();
  GpMarginalLikelihood r;
  r.value =
      lmlValue(q, 2.0 * llt.matrixLLT().diagonal().array().log().sum(), n, opt.profile_amplitudes);
  if (r.value == kMinusInf) throw not_pd();
  // w_c = 1 / (2 s_c^2) (header).
  const Eigen::VectorXd w = opt.profile_amplitudes ? Eigen::VectorXd(n / (2.0 * q.array()))
                                                   : Eigen::VectorXd::Constant(q.size(), 0.5);
  const Eigen::MatrixXd A_inv = llt.solve(Eigen::MatrixXd::Identity(Z.rows(), Z.rows()));
  const Eigen::MatrixXd dK = (K.array() * D.array() / (length_scale * length_scale)).matrix();
  double data_l = 0.0, data_g = 0.0;
  for (Eigen::Index c = 0; c < Yi.cols(); ++c) {
    data_l += w[c] * alpha.col(c).dot(dK * alpha.col(c));
    data_g += w[c] * alpha.col(c).squaredNorm();
  }
  // tr(A^{-1} dK) = sum of the elementwise product (both symmetric).
  r.d_log_length = data_l - 0.5 * C * (A_inv.array() * dK.array()).sum();
  r.d_log_noise = noise_ratio * (data_g - 0.5 * C * A_inv.trace());
  return r;
}

LengthScaleFit maximiseGpMarginalLikelihood(const Eigen::MatrixXd& Z, const Eigen::MatrixXd& Y,
                                            const GpLengthScaleOptions& opt) {
  checkData(Z, Y);
  requireValid(opt);
  LengthScaleFit fit;
  const double l_med = medianHeuristic(Z);
  const Eigen::MatrixXd D = squaredDistances(Z), Yi = informativeColumns(Y);
  if (Yi.cols() == 0 || D.maxCoeff() == 0.0) {  // L is the same for every l
    fit.length_scale = l_med;
    fit.fell_back_to_median = true;
    return fit;
  }
  const double g_lo = std::log(opt.min_noise_ratio), g_hi = std::log(opt.max_noise_ratio);
  // About one grid point per e-fold of g.
  const int g_grid = std::max(3, static_cast<int>(std::ceil(g_hi - g_lo)) + 1);
  // max over g of L at theta = log l, and where it is attained.
  auto best_noise = [&](double theta) {
    ++fit.evaluations;
    const NoiseProfile L(rbfGram(D, std::exp(theta)), Yi, opt.profile_amplitudes);
    if (opt.noise_ratio) return Maximum1d{std::log(*opt.noise_ratio), L.at(*opt.noise_ratio)};
    return maximise1d(L, g_lo, g_hi, g_grid, opt.tolerance);
  };
  const Maximum1d l_best =
      maximise1d([&](double theta) { return best_noise(theta).value; }, std::log(l_med / opt.span),
                 std::log(l_med * opt.span), opt.grid_points, opt.tolerance);
  if (l_best.value == kMinusInf)
    throw std::invalid_argument(
        "GP length scale: K + g I is not positive definite for any l on the grid; raise "
        "noise_ratio (or min_noise_ratio when it is estimated)");
  const Maximum1d g_best = best_noise(l_best.x);
  fit.length_scale = std::exp(l_best.x);
  fit.noise_ratio = opt.noise_ratio ? *opt.noise_ratio : std::exp(g_best.x);
  fit.log_marginal_likelihood = l_best.value;
  fit.at_grid_edge = l_best.at_edge;
  fit.noise_at_bound = !opt.noise_ratio && g_best.at_edge;
  return fit;
}

double medianHeuristic(const Eigen::MatrixXd& X) {
  if (X.rows() < 2) return kDegenerateLengthScale;
  // Whether more than half of the pairs coincide, i.e. the median squared distance is 0, where
  // the core's heuristic has no scale to offer.
  std::size_t zero = 0, pairs = 0;
  double nonzero_sum = 0.0;
  for (Eigen::Index a = 0; a < X.rows(); ++a)
    for (Eigen::Index b = 0; b < a; ++b) {
      const double d2 = (X.row(a) - X.row(b)).squaredNorm();
      ++pairs;
      if (d2 == 0.0)
        ++zero;
      else
        nonzero_sum += d2;
    }
  if (zero == pairs) return kDegenerateLengthScale;
  if (zero > pairs / 2) return std::sqrt(0.5 * nonzero_sum / static_cast<double>(pairs - zero));
  return medianHeuristicLengthScale(X);
}

LengthScaleFit fitInputLengthScale(LengthScaleMethod method, const Eigen::MatrixXd& Z,
                                   const Eigen::MatrixXd& Y, const GpLengthScaleOptions& opt) {
  if (method == LengthScaleMethod::MarginalLikelihood)
    return maximiseGpMarginalLikelihood(Z, Y, opt);
  checkData(Z, Y);
  LengthScaleFit fit;
  fit.length_scale = medianHeuristic(Z);
  return fit;
}

}  // namespace drcmpc
