#include "study/mmd.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/predict/rbf_kernel.h"

namespace drcmpc {
namespace {

// Sum of k over all pairs (i, j) of rows of A and B, and the part with i == j when A is B.
struct KernelSum {
  double all = 0.0;
  double diagonal = 0.0;
};

KernelSum kernelSum(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const RbfKernel& k,
                    bool same) {
  KernelSum s;
  for (Eigen::Index i = 0; i < A.rows(); ++i)
    for (Eigen::Index j = 0; j < B.rows(); ++j) {
      const double v = k(A.row(i).transpose(), B.row(j).transpose());
      s.all += v;
      if (same && i == j) s.diagonal += v;
    }
  return s;
}

}  // namespace

MmdEstimate empiricalMmd(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y, double length_scale) {
  if (X.rows() < 1 || Y.rows() < 1) throw std::invalid_argument("mmd: both samples need a point");
  if (X.cols() != Y.cols()) throw std::invalid_argument("mmd: samples of different dimension");
  if (!(length_scale > 0.0) || !std::isfinite(length_scale))
    throw std::invalid_argument("mmd: the length scale must be a finite number > 0");
  const RbfKernel k(length_scale);
  const double n = static_cast<double>(X.rows()), m = static_cast<double>(Y.rows());
  const KernelSum xx = kernelSum(X, X, k, true), yy = kernelSum(Y, Y, k, true),
                  xy = kernelSum(X, Y, k, false);
  MmdEstimate e;
  e.n = static_cast<int>(X.rows());
  e.m = static_cast<int>(Y.rows());
  e.length_scale = length_scale;
  // Rounding can take a V-statistic of (nearly) equal samples a few ulps below 0.
  e.mmd2_biased = std::max(0.0, xx.all / (n * n) + yy.all / (m * m) - 2.0 * xy.all / (n * m));
  e.mmd_biased = std::sqrt(e.mmd2_biased);
  if (X.rows() >= 2 && Y.rows() >= 2)
    e.mmd2_unbiased = (xx.all - xx.diagonal) / (n * (n - 1.0)) +
                      (yy.all - yy.diagonal) / (m * (m - 1.0)) - 2.0 * xy.all / (n * m);
  return e;
}

}  // namespace drcmpc
