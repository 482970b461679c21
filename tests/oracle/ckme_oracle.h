#pragma once
// The CKME's weights and prediction recomputed from a model file's data (docs/model-format.md,
// docs/problem.md section 4):
//
//   z_i     = [p(0) - o, p(1) - p(0), ..., p(i-1) - p(0), p_obs(0) - o, (v cos th, v sin th)_obs]
//   beta(z) = (K_Z + N_s lambda I)^{-1} k(z),   k_j(z) = exp(-||z - Z_j||^2 / (2 l_in^2))
//   p_cx(i) = base_i + sum_j beta_j(z_i) P_j,   base_i = p_cv(i) (residual_cv) or o (position)
//
// with o = (px_ego(0), 0) in the ego_relative_x frame, (0, 0) in the absolute one. The Gram
// matrix and the solve (Eigen's LDLT) are the oracle's own.
#include <Eigen/Dense>
#include <vector>

#include "bicycle_oracle.h"           // State
#include "core/predict/ckme_model.h"  // the model file's data

namespace drcmpc::oracle {

// The CKME sample weights beta(z) = (K_Z + N_s lambda I)^{-1} k(z) of step i (1..N) at context
// z, and the context z_i of the ego's positions p(0..i-1) and the obstacle's state.
Eigen::VectorXd ckmeWeights(const CkmeModel& model, int i, const Eigen::VectorXd& z);
Eigen::VectorXd ckmeContext(const CkmeModel& model, int i, const std::vector<State>& ego,
                            const State& obstacle);
// The world position step i's outputs are added to (constant velocity or the frame's origin).
Eigen::Vector2d ckmeBase(const CkmeModel& model, int i, const State& ego0, const State& obstacle);

// The RBF Gram matrix exp(-||x_a - x_b||^2 / (2 l^2)) over the rows of X.
Eigen::MatrixXd rbfGram(const Eigen::MatrixXd& X, double length);

}  // namespace drcmpc::oracle
