#include "core/predict/fitted_ckme.h"

namespace drcmpc {

FittedCkme::FittedCkme(CkmeModel model, const EmbeddingFeatureOptions& features)
    : model_(std::move(model)) {
  model_.validate();
  steps_.reserve(model_.steps.size());
  for (const CkmeStepData& d : model_.steps) {
    steps_.emplace_back(d, model_.lambda);
    const CkmeStep& st = steps_.back();
    const Eigen::Index ns = st.samples();
    DrStepData dr;
    const bool virt = hasVirtualSample();
    dr.Y.setZero(ns + (virt ? 1 : 0), 2);
    dr.Y.topRows(ns) = st.outputs();
    dr.phi = embeddingFeatures(RbfKernel(d.output_length_scale).gram(dr.Y), features);
    embeddingWeightMaps(st, virt, dr.phi, dr.e, dr.M);
    dr_.push_back(std::move(dr));
  }
}

void embeddingWeightMaps(const CkmeStep& st, bool virtual_sample, const Eigen::MatrixXd& phi,
                         Eigen::VectorXd& e, Eigen::MatrixXd& M) {
  const Eigen::Index ns = st.samples();
  if (virtual_sample) {
    // The virtual sample's weight is 1 - sum(beta): b = phi_v + (Phi_s - 1 phi_v)^T beta.
    const Eigen::RowVectorXd phi_v = phi.row(ns);
    const Eigen::VectorXd a = st.weightMap() * Eigen::VectorXd::Ones(ns);
    e = phi_v.transpose();
    M = st.weightMap() * phi.topRows(ns) - a * phi_v;
  } else {
    e.setZero(phi.cols());
    M = st.weightMap() * phi.topRows(ns);
  }
}

Eigen::VectorXd FittedCkme::sampleWeights(const Eigen::VectorXd& beta) const {
  if (!hasVirtualSample()) return beta;
  Eigen::VectorXd w(beta.size() + 1);
  w.head(beta.size()) = beta;
  w[beta.size()] = 1.0 - beta.sum();
  return w;
}

CkmePredictor::CkmePredictor(std::shared_ptr<const FittedCkme> ckme) : ckme_(std::move(ckme)) {
  const int N = ckme_->horizon();
  z_fixed_.resize(static_cast<size_t>(N));
  base_.resize(static_cast<size_t>(N));
  for (int i = 1; i <= N; ++i)
    z_fixed_[static_cast<size_t>(i - 1)].setZero(ckme_->model().contextDim(i));
}

void CkmePredictor::prepare(const State& ego0, const State& obstacle0) {
  const ContextSpec spec = ckme_->spec();
  p0_ = ego0.head<2>();
  // The plan's slots are filled at every query; p(0) stands in for them here.
  const Eigen::Matrix2Xd filler = p0_.replicate(1, ckme_->horizon());
  for (int i = 1; i <= ckme_->horizon(); ++i) {
    buildContext(spec, i, filler, obstacle0, z_fixed_[static_cast<size_t>(i - 1)]);
    base_[static_cast<size_t>(i - 1)] = predictionBase(spec, i, ego0[kPx], obstacle0);
  }
}

void CkmePredictor::context(int i, const Eigen::Ref<const Eigen::VectorXd>& plan,
                            Eigen::VectorXd& z) const {
  z = z_fixed_[static_cast<size_t>(i - 1)];
  for (int k = 1; k < i; ++k) z.segment<2>(2 * k) = plan.segment<2>(2 * (k - 1)) - p0_;
}

Eigen::Vector2d CkmePredictor::mean(int i, const Eigen::Ref<const Eigen::VectorXd>& plan,
                                    Eigen::MatrixXd* dq) const {
  const CkmeStep& st = ckme_->step(i);
  context(i, plan, z_);
  st.kernelVector(z_, k_);
  if (dq) {
    st.inputKernel().jacobian(st.contexts(), z_, k_, G_);
    *dq = st.meanMap().transpose() * G_.middleCols(2, 2 * (i - 1));
  }
  return base(i) + st.meanMap().transpose() * k_;
}

void CkmePredictor::meanHessian(int i, const Eigen::Ref<const Eigen::VectorXd>& plan,
                                const Eigen::Vector2d& weights, Eigen::MatrixXd& H) const {
  const CkmeStep& st = ckme_->step(i);
  context(i, plan, z_);
  st.kernelVector(z_, k_);
  output_weights_ = st.meanMap() * weights;
  st.inputKernel().weightedHessian(st.contexts(), z_, k_, output_weights_, Hz_);
  H = Hz_.block(2, 2, 2 * (i - 1), 2 * (i - 1));
}

}  // namespace drcmpc
