#include "core/ocp/nlp.h"

#include <limits>
#include <stdexcept>

namespace drcmpc {

void appendLowerBlock(const std::vector<int>& idx, std::vector<SparseEntry>& out) {
  for (size_t a = 0; a < idx.size(); ++a)
    for (size_t b = 0; b <= a; ++b) out.push_back(lowerEntry(idx[a], idx[b]));
}

int fillLowerBlock(const Eigen::Ref<const Eigen::MatrixXd>& H, double* vals) {
  int k = 0;
  for (Eigen::Index a = 0; a < H.rows(); ++a)
    for (Eigen::Index b = 0; b <= a; ++b) vals[k++] = H(a, b);
  return k;
}

Nlp::Nlp(int variables)
    : n_(variables),
      x_lo_(Eigen::VectorXd::Constant(variables, -std::numeric_limits<double>::infinity())),
      x_hi_(Eigen::VectorXd::Constant(variables, std::numeric_limits<double>::infinity())) {}

void Nlp::finalize() {
  if (finalized_) throw std::logic_error("Nlp::finalize called twice");
  m_ = 0;
  std::vector<SparseEntry> tmp;
  for (const auto& c : costs_) {
    hess_offset_c_.push_back(static_cast<int>(hess_.size()));
    c->hessianStructure(hess_);
  }
  for (const auto& s : constraints_) {
    row_offset_.push_back(m_);
    jac_offset_.push_back(static_cast<int>(jac_.size()));
    tmp.clear();
    s->jacobianStructure(tmp);
    for (const SparseEntry& e : tmp) {
      if (e.row < 0 || e.row >= s->rows() || e.col < 0 || e.col >= n_)
        throw std::logic_error("constraint set " + s->name() + ": Jacobian entry out of range");
      jac_.push_back({e.row + m_, e.col});
    }
    hess_offset_s_.push_back(static_cast<int>(hess_.size()));
    s->hessianStructure(hess_);
    m_ += s->rows();
  }
  for (const SparseEntry& e : hess_)
    if (e.row < e.col || e.row >= n_ || e.col < 0)
      throw std::logic_error("Hessian entry outside the lower triangle");
  finalized_ = true;
}

int Nlp::rowOffset(const ConstraintSet* s) const {
  for (size_t k = 0; k < constraints_.size(); ++k)
    if (constraints_[k].get() == s) return row_offset_[k];
  throw std::logic_error("constraint set not part of this NLP");
}

double Nlp::objective(const Eigen::VectorXd& x) const {
  double f = 0.0;
  for (const auto& c : costs_) f += c->value(x);
  return f;
}

void Nlp::gradient(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> grad) const {
  grad.setZero();
  for (const auto& c : costs_) c->addGradient(x, grad);
}

void Nlp::constraintValues(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> g) const {
  for (size_t k = 0; k < constraints_.size(); ++k)
    constraints_[k]->values(x, g.segment(row_offset_[k], constraints_[k]->rows()));
}

void Nlp::constraintBounds(Eigen::Ref<Eigen::VectorXd> lo, Eigen::Ref<Eigen::VectorXd> hi) const {
  for (size_t k = 0; k < constraints_.size(); ++k) {
    const int r = constraints_[k]->rows();
    constraints_[k]->bounds(lo.segment(row_offset_[k], r), hi.segment(row_offset_[k], r));
  }
}

void Nlp::jacobianValues(const Eigen::VectorXd& x, double* vals) const {
  for (size_t k = 0; k < constraints_.size(); ++k)
    constraints_[k]->jacobianValues(x, vals + jac_offset_[k]);
}

void Nlp::hessianValues(const Eigen::VectorXd& x, double obj_factor,
                        const Eigen::Ref<const Eigen::VectorXd>& lambda, double* vals) const {
  for (size_t k = 0; k < costs_.size(); ++k)
    costs_[k]->hessianValues(x, obj_factor, vals + hess_offset_c_[k]);
  for (size_t k = 0; k < constraints_.size(); ++k)
    constraints_[k]->hessianValues(x, lambda.segment(row_offset_[k], constraints_[k]->rows()),
                                   vals + hess_offset_s_[k]);
}

}  // namespace drcmpc
