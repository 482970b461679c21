#pragma once
// Collision avoidance against a point prediction (paper eq:mpc_safe_constraint,
// eq:safety_constraint), one row per step i = 1..N for one obstacle:
//
//   R = d_safe - ||p(i) - q_i(plan)||^2 <= 0    written as   -||p(i) - q_i||^2 [- sigma_i] <= -d_safe
//
// so d_safe lives in the bounds. q_i is the predictor's mean: constant velocity (NMPC) or the
// CKME conditioned on the ego's planned positions p(1..i-1) (CMPC), whose exact derivatives
// enter the Jacobian and Hessian. sigma_i is the L1 slack of the soft problem.
#include "core/ocp/nlp.h"
#include "core/ocp/ocp_layout.h"
#include "core/predict/obstacle_predictor.h"

namespace drcmpc {

class SafetyConstraint final : public ConstraintSet {
 public:
  SafetyConstraint(const OcpLayout& layout, int obstacle, const ObstaclePredictor& predictor);
  std::string name() const override { return "safety[" + std::to_string(obstacle_) + "]"; }
  int rows() const override { return layout_.horizon; }
  void setSquaredSafeDistance(double squared_distance) {
    squared_safe_distance_ = squared_distance;
  }
  void bounds(Eigen::Ref<Eigen::VectorXd> lo, Eigen::Ref<Eigen::VectorXd> hi) const override;
  void values(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> g) const override;
  void jacobianStructure(std::vector<SparseEntry>& out) const override;
  void jacobianValues(const Eigen::VectorXd& x, double* vals) const override;
  void hessianStructure(std::vector<SparseEntry>& out) const override;
  void hessianValues(const Eigen::VectorXd& x, const Eigen::Ref<const Eigen::VectorXd>& lambda,
                     double* vals) const override;

 private:
  // [p(1); ...; p(n)] for the predictor's dependence n at step i.
  const Eigen::VectorXd& plan(const Eigen::VectorXd& x, int i) const;
  std::vector<int> blockIndices(int i) const;  // [plan vars..., px(i), py(i)]
  OcpLayout layout_;
  int obstacle_;
  const ObstaclePredictor& pred_;
  double squared_safe_distance_ = 0.5;
  mutable Eigen::VectorXd plan_;
  mutable Eigen::MatrixXd dq_, Hq_, H_, Jr_;
};

// Stacks the planned ego positions p(1..n) from the NLP vector.
void stackPlan(const OcpLayout& L, const Eigen::VectorXd& x, int n, Eigen::VectorXd& plan);

}  // namespace drcmpc
