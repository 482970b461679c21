#pragma once
// A nonlinear program assembled from named, composable sets (in the manner of ifopt):
//
//   min_x  sum_c cost_c(x)   s.t.  lo_s <= g_s(x) <= hi_s  for every constraint set s,
//          x_lo <= x <= x_hi
//
// Each set gives its values, bounds, and the values of its own Jacobian block and of its own
// block of the Lagrangian's Hessian (exact; no quasi-Newton). Sparsity patterns are declared once
// by structure() and never change afterwards, so the solver's symbolic analysis is reused and
// nothing is rebuilt between solves. Constants belong in bounds where they can (d_safe does).
// Hessian entries are lower-triangular (row >= col) in global indices; duplicates are summed by
// the solver.
#include <Eigen/Dense>
#include <memory>
#include <string>
#include <vector>

namespace drcmpc {

struct SparseEntry {
  int row = 0;
  int col = 0;
};

// Appends the lower triangle of the dense symmetric block over the global indices idx, in the
// order fillLowerBlock writes values.
void appendLowerBlock(const std::vector<int>& idx, std::vector<SparseEntry>& out);
// Writes the lower triangle of H (block over idx, |idx| x |idx|) in appendLowerBlock's order;
// returns the number of values written.
int fillLowerBlock(const Eigen::Ref<const Eigen::MatrixXd>& H, double* vals);
inline SparseEntry lowerEntry(int a, int b) {
  return a >= b ? SparseEntry{a, b} : SparseEntry{b, a};
}

class ConstraintSet {
 public:
  virtual ~ConstraintSet() = default;
  virtual std::string name() const = 0;
  virtual int rows() const = 0;
  virtual void bounds(Eigen::Ref<Eigen::VectorXd> lo, Eigen::Ref<Eigen::VectorXd> hi) const = 0;
  virtual void values(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> g) const = 0;
  // Rows are local (0..rows-1), columns global.
  virtual void jacobianStructure(std::vector<SparseEntry>& out) const = 0;
  virtual void jacobianValues(const Eigen::VectorXd& x, double* vals) const = 0;
  // sum_r lambda_r d^2 g_r / dx^2, global indices.
  virtual void hessianStructure(std::vector<SparseEntry>& out) const = 0;
  virtual void hessianValues(const Eigen::VectorXd& x,
                             const Eigen::Ref<const Eigen::VectorXd>& lambda,
                             double* vals) const = 0;
};

class CostTerm {
 public:
  virtual ~CostTerm() = default;
  virtual std::string name() const = 0;
  virtual double value(const Eigen::VectorXd& x) const = 0;
  virtual void addGradient(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> grad) const = 0;
  virtual void hessianStructure(std::vector<SparseEntry>& out) const = 0;
  // scale * d^2 cost / dx^2
  virtual void hessianValues(const Eigen::VectorXd& x, double scale, double* vals) const = 0;
};

class Nlp {
 public:
  explicit Nlp(int variables);
  int variables() const { return n_; }
  int constraints() const { return m_; }
  Eigen::VectorXd& lowerBounds() { return x_lo_; }
  Eigen::VectorXd& upperBounds() { return x_hi_; }
  const Eigen::VectorXd& lowerBounds() const { return x_lo_; }
  const Eigen::VectorXd& upperBounds() const { return x_hi_; }

  // Sets are added before finalize(); afterwards the structure is frozen.
  template <class T>
  T* addConstraintSet(std::unique_ptr<T> s) {
    T* raw = s.get();
    constraints_.push_back(std::move(s));
    return raw;
  }
  template <class T>
  T* addCost(std::unique_ptr<T> c) {
    T* raw = c.get();
    costs_.push_back(std::move(c));
    return raw;
  }
  void finalize();

  // Row offset of a constraint set (after finalize()).
  int rowOffset(const ConstraintSet* s) const;

  double objective(const Eigen::VectorXd& x) const;
  void gradient(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> grad) const;
  void constraintValues(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> g) const;
  void constraintBounds(Eigen::Ref<Eigen::VectorXd> lo, Eigen::Ref<Eigen::VectorXd> hi) const;
  const std::vector<SparseEntry>& jacobianStructure() const { return jac_; }
  const std::vector<SparseEntry>& hessianStructure() const { return hess_; }
  void jacobianValues(const Eigen::VectorXd& x, double* vals) const;
  void hessianValues(const Eigen::VectorXd& x, double obj_factor,
                     const Eigen::Ref<const Eigen::VectorXd>& lambda, double* vals) const;

 private:
  int n_, m_ = 0;
  bool finalized_ = false;
  Eigen::VectorXd x_lo_, x_hi_;
  std::vector<std::unique_ptr<ConstraintSet>> constraints_;
  std::vector<std::unique_ptr<CostTerm>> costs_;
  std::vector<int> row_offset_, jac_offset_, hess_offset_c_, hess_offset_s_;
  std::vector<SparseEntry> jac_, hess_;
};

}  // namespace drcmpc
