#include "core/risk/ball_centre.h"

#include <stdexcept>
#include <vector>

#include "core/predict/fitted_ckme.h"
#include "core/risk/simplex_distance.h"

namespace drcmpc {

const char* toString(DrCentre c) { return c == DrCentre::Embedding ? "embedding" : "distribution"; }

DrCentre drCentreFromName(const std::string& name) {
  if (name == "distribution") return DrCentre::Distribution;
  if (name == "embedding") return DrCentre::Embedding;
  throw std::invalid_argument("dr_centre must be \"distribution\" or \"embedding\", got \"" + name +
                              "\"");
}

Eigen::VectorXd distributionCentre(const Eigen::VectorXd& beta) { return projectOntoSimplex(beta); }

BallCentre::BallCentre(const CkmeStep& step, bool virtual_sample, const Eigen::MatrixXd& phi)
    : phi_(phi) {
  const Eigen::Index m = step.samples() + (virtual_sample ? 1 : 0);
  if (phi.rows() < m) throw std::invalid_argument("BallCentre: fewer features than samples");
  // With the identity as features, the weight maps are the sample weights' own: beta = a + A^T k.
  embeddingWeightMaps(step, virtual_sample, Eigen::MatrixXd::Identity(m, m), a_, A_);
  e_emb_ = phi_.topRows(m).transpose() * a_;
  M_emb_ = A_ * phi_.topRows(m);
}

void BallCentre::evaluate(DrCentre centre, const Eigen::VectorXd& k) const {
  if (centre == DrCentre::Embedding) {
    e_ = e_emb_;
    M_ = M_emb_;
    b_ = e_;
    b_.noalias() += M_.transpose() * k;
    return;
  }
  beta_ = a_;
  beta_.noalias() += A_.transpose() * k;
  const Eigen::VectorXd c = distributionCentre(beta_);
  const Eigen::Index m = a_.size(), r = phi_.cols();
  std::vector<Eigen::Index> active;
  for (Eigen::Index j = 0; j < m; ++j)
    if (c[j] > 0.0) active.push_back(j);
  // (I - 1 1^T / |S|) Phi_S: the active rows of Phi less their mean.
  const Eigen::Index s = static_cast<Eigen::Index>(active.size());
  centred_.resize(s, r);
  for (Eigen::Index q = 0; q < s; ++q) centred_.row(q) = phi_.row(active[static_cast<size_t>(q)]);
  const Eigen::RowVectorXd mean = centred_.colwise().mean();
  centred_.rowwise() -= mean;
  M_.setZero(A_.rows(), r);
  for (Eigen::Index q = 0; q < s; ++q)
    M_.noalias() += A_.col(active[static_cast<size_t>(q)]) * centred_.row(q);
  b_.noalias() = phi_.topRows(m).transpose() * c;
  e_ = b_;
  e_.noalias() -= M_.transpose() * k;
}

}  // namespace drcmpc
