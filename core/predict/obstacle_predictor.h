#pragma once
// Predictors of an obstacle's future positions p_obs(i), i = 1..N, chosen by name.
//
// A prediction may depend on the ego's own plan (CKME: z_i holds p(1..i-1), which are decision
// variables), so predictors expose the mean together with its exact Jacobian and weighted Hessian
// in the planned ego positions. Every query uses "plan" = [p(1); ...; p(n)] stacked (2n entries,
// world frame) with n = dependence(i).
#include <Eigen/Dense>
#include <memory>
#include <string>

#include "core/model/bicycle.h"

namespace drcmpc {

class ObstaclePredictor {
 public:
  virtual ~ObstaclePredictor() = default;
  virtual const char* name() const = 0;  // "constant_velocity" | "ckme"
  // Fixes what is known at the start of one solve. Called before every solve.
  virtual void prepare(const State& ego0, const State& obstacle0) = 0;
  // How many planned positions p(1..n) the prediction at step i depends on.
  virtual int dependence(int i) const = 0;
  // Mean position at step i; fills dq (2 x 2n) when non-null.
  virtual Eigen::Vector2d mean(int i, const Eigen::Ref<const Eigen::VectorXd>& plan,
                               Eigen::MatrixXd* dq) const = 0;
  // H = sum_m weights_m d^2 q_m / d plan^2  (2n x 2n).
  virtual void meanHessian(int i, const Eigen::Ref<const Eigen::VectorXd>& plan,
                           const Eigen::Vector2d& weights, Eigen::MatrixXd& H) const = 0;
};

// NMPC's prediction: the obstacle keeps its speed and heading (paper "Constant Velocity
// Assumption").
class ConstantVelocityPredictor final : public ObstaclePredictor {
 public:
  explicit ConstantVelocityPredictor(double dt) : dt_(dt) {}
  const char* name() const override { return "constant_velocity"; }
  void prepare(const State&, const State& obstacle0) override { obstacle0_ = obstacle0; }
  int dependence(int) const override { return 0; }
  Eigen::Vector2d mean(int i, const Eigen::Ref<const Eigen::VectorXd>&,
                       Eigen::MatrixXd* dq) const override;
  void meanHessian(int, const Eigen::Ref<const Eigen::VectorXd>&, const Eigen::Vector2d&,
                   Eigen::MatrixXd& H) const override {
    H.resize(0, 0);
  }

 private:
  double dt_;
  State obstacle0_ = State::Zero();
};

}  // namespace drcmpc
