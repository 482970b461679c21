#include "core/risk/barrier_core.h"

#include <algorithm>

namespace drcmpc {

void RowSpaceBasis::compute(const Mat& phi) {
  const int m = static_cast<int>(phi.rows()), r = static_cast<int>(phi.cols());
  gt_.resize(r + 1, m);
  gt_.row(0).setOnes();
  gt_.bottomRows(r) = phi.transpose();
  // Only exact (rounding-level) dependence is treated as null: zeroing a genuinely small column
  // would drop gradient terms of size |column| / slack, which are not small near the optimum.
  qr_.setThreshold(64 * std::numeric_limits<double>::epsilon() * std::max(m, r + 1));
  qr_.compute(gt_);
  rank_ = static_cast<int>(qr_.rank());
  // Q = H_0 ... H_{p-1}, applied reflector by reflector to the identity (no allocation).
  q_.resize(r + 1, r + 1);
  work_.resize(r + 1);
  q_.setIdentity();
  const auto& packed = qr_.matrixQR();
  for (int i = std::min(r + 1, m) - 1; i >= 0; --i) {
    const int len = r + 1 - i;
    q_.bottomRightCorner(len, len).applyHouseholderOnTheLeft(packed.col(i).tail(len - 1),
                                                             qr_.hCoeffs()(i), work_.data());
  }
  kmat_.resize(m, rank_);
  kmat_.noalias() = gt_.transpose() * q_.leftCols(rank_);
}

}  // namespace drcmpc
