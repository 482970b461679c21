#include "trainer/epsilon_bootstrap.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "core/predict/rbf_kernel.h"
#include "trainer/seed_stream.h"

namespace drcmpc {

bool EpsilonBootstrapOptions::isValid(std::string* error) const {
  if (resamples < 1) {
    if (error) *error = "resamples (B) must be at least 1";
    return false;
  }
  return true;
}

namespace {

Eigen::MatrixXd ridgeSolve(const Eigen::MatrixXd& K, double ridge, const Eigen::MatrixXd& rhs) {
  Eigen::MatrixXd A = K;
  A.diagonal().array() += ridge;
  const Eigen::LLT<Eigen::MatrixXd> llt(A);
  if (llt.info() != Eigen::Success)
    throw std::invalid_argument("epsilon bootstrap: K + N_s lambda I is not positive definite");
  return llt.solve(rhs);
}

}  // namespace

EmbeddingBootstrap::EmbeddingBootstrap(const CkmeStepData& step, double lambda, CkmeOutput output,
                                       const Eigen::MatrixXd& held_out_contexts, DrCentre centre)
    : ridge_(static_cast<double>(step.Z.rows()) * lambda),
      virtual_sample_(output == CkmeOutput::ResidualCv),
      centre_(centre) {
  const Eigen::Index ns = step.Z.rows(), h = held_out_contexts.rows();
  if (ns < 1 || step.P.rows() != ns || step.P.cols() != 2)
    throw std::invalid_argument(
        "epsilon bootstrap: the step needs N_s >= 1 pairs (Z, P), P 2 wide");
  if (h < 1 || held_out_contexts.cols() != step.Z.cols())
    throw std::invalid_argument("epsilon bootstrap: needs at least one held-out context of width " +
                                std::to_string(step.Z.cols()));
  if (!(lambda > 0.0)) throw std::invalid_argument("epsilon bootstrap: lambda must be positive");
  const RbfKernel kin(step.input_length_scale);
  Kss_ = kin.gram(step.Z);
  Khs_.resize(h, ns);
  Eigen::VectorXd k;
  for (Eigen::Index c = 0; c < h; ++c) {
    kin.vector(step.Z, held_out_contexts.row(c).transpose(), k);
    Khs_.row(c) = k.transpose();
  }
  beta_ = ridgeSolve(Kss_, ridge_, Khs_.transpose());  // ns x h
  // Output samples of the embedding: the training outputs, plus the virtual residual-0 sample.
  Eigen::MatrixXd Y = Eigen::MatrixXd::Zero(ns + (virtual_sample_ ? 1 : 0), 2);
  Y.topRows(ns) = step.P;
  Ky_ = RbfKernel(step.output_length_scale).gram(Y);
}

Eigen::RowVectorXd EmbeddingBootstrap::distances(const std::vector<int>& r) const {
  const Eigen::Index ns = Kss_.rows();
  if (static_cast<Eigen::Index>(r.size()) != ns)
    throw std::invalid_argument("epsilon bootstrap: a resample must have N_s indices");
  for (int ra : r)
    if (ra < 0 || ra >= ns) throw std::invalid_argument("epsilon bootstrap: index out of range");
  Eigen::MatrixXd Krr(ns, ns), Krh(ns, Khs_.rows());
  for (Eigen::Index a = 0; a < ns; ++a) {
    Krh.row(a) = Khs_.col(r[static_cast<size_t>(a)]).transpose();
    for (Eigen::Index c = 0; c < ns; ++c)
      Krr(a, c) = Kss_(r[static_cast<size_t>(a)], r[static_cast<size_t>(c)]);
  }
  const Eigen::MatrixXd beta_r = ridgeSolve(Krr, ridge_, Krh);  // on the resampled pairs
  // d = beta - w, w collapsing the resampled pairs onto the originals they copy.
  Eigen::MatrixXd d(Ky_.rows(), Khs_.rows());
  d.topRows(ns) = beta_;
  for (Eigen::Index a = 0; a < ns; ++a) d.row(r[static_cast<size_t>(a)]) -= beta_r.row(a);
  if (virtual_sample_) d.row(ns) = -d.topRows(ns).colwise().sum();
  if (centre_ == DrCentre::Distribution) {
    // Each embedding replaced by its centre, the simplex projection of its completed weights on
    // its own samples (as the planner would centre the refit CKME, whose samples are the
    // resampled pairs, repeats included); the refit's centre is then collapsed onto the originals.
    for (Eigen::Index c = 0; c < d.cols(); ++c) {
      Eigen::VectorXd mu(ns + (virtual_sample_ ? 1 : 0)), refit(mu.size());
      mu.head(ns) = beta_.col(c);
      refit.head(ns) = beta_r.col(c);
      if (virtual_sample_) {
        mu[ns] = 1.0 - mu.head(ns).sum();
        refit[ns] = 1.0 - refit.head(ns).sum();
      }
      const Eigen::VectorXd refit_centre = distributionCentre(refit);
      Eigen::VectorXd col = distributionCentre(mu);
      for (Eigen::Index a = 0; a < ns; ++a) col[r[static_cast<size_t>(a)]] -= refit_centre[a];
      if (virtual_sample_) col[ns] -= refit_centre[ns];
      d.col(c) = col;
    }
  }
  const Eigen::RowVectorXd d2 = (d.array() * (Ky_ * d).array()).colwise().sum();
  // d^T K_Y d >= 0 in exact arithmetic; rounding can leave -1e-17.
  return d2.cwiseMax(0.0).cwiseSqrt();
}

Eigen::MatrixXd bootstrapEmbeddingDistances(const CkmeStepData& step, double lambda,
                                            CkmeOutput output,
                                            const Eigen::MatrixXd& held_out_contexts,
                                            const EpsilonBootstrapOptions& opt) {
  std::string error;
  if (!opt.isValid(&error)) throw std::invalid_argument("EpsilonBootstrapOptions: " + error);
  const EmbeddingBootstrap boot(step, lambda, output, held_out_contexts, opt.centre);
  const int ns = boot.samples();
  std::mt19937_64 rng(opt.seed);
  Eigen::MatrixXd distances(opt.resamples, held_out_contexts.rows());
  std::vector<int> r(static_cast<size_t>(ns));
  for (int b = 0; b < opt.resamples; ++b) {
    for (int& ra : r) ra = static_cast<int>(uniformIndex(rng, static_cast<std::uint64_t>(ns)));
    distances.row(b) = boot.distances(r);
  }
  return distances;
}

double empiricalQuantile(const Eigen::MatrixXd& values, double conf) {
  if (!(conf > 0.0 && conf <= 1.0))
    throw std::invalid_argument("quantile: conf must be in (0, 1], got " + std::to_string(conf));
  if (values.size() < 1) throw std::invalid_argument("quantile: no values");
  std::vector<double> v(values.data(), values.data() + values.size());
  // ceil(conf n), guarded against conf n landing one rounding error above an integer
  // (0.07 * 100 = 7.000000000000001 must select the 7th value, not the 8th). Still
  // non-decreasing in conf.
  const double n = static_cast<double>(v.size());
  auto rank = static_cast<size_t>(std::ceil(conf * n * (1.0 - 1e-12)));
  rank = std::clamp<size_t>(rank, 1, v.size());
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(rank - 1), v.end());
  return v[rank - 1];
}

double calibrateEpsilon(const CkmeStepData& step, double lambda, CkmeOutput output,
                        const Eigen::MatrixXd& held_out_contexts, double conf,
                        const EpsilonBootstrapOptions& opt) {
  return empiricalQuantile(
      bootstrapEmbeddingDistances(step, lambda, output, held_out_contexts, opt), conf);
}

}  // namespace drcmpc
