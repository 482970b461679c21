#pragma once
// How contexts z_i and outputs are formed from world-frame positions (paper
// eq:contextual_prediction; docs/problem.md section 4.2). Trainer and planner both use these, so a
// model's datasets and the planner's queries can never disagree.
//
//   o      = (px_ego(0), 0) in the ego_relative_x frame, (0, 0) in the absolute frame
//   z_i    = [p(0) - o, p(1) - p(0), ..., p(i-1) - p(0), p_obs(0) - o, (v cos th, v sin th)_obs]
//   p_cv(i)= p_obs(0) + i Ts v_obs(0) [cos th_obs(0), sin th_obs(0)]
//   output = p_obs(i) - p_cv(i)   (residual_cv)      or   p_obs(i) - o   (position)
//   base_i = p_cv(i)              (residual_cv)      or   o              (position)
// so that a predicted output y maps back to the world as base_i + y.
#include <Eigen/Dense>

#include "core/model/bicycle.h"
#include "core/predict/ckme_model.h"

namespace drcmpc {

struct ContextSpec {
  CkmeFrame frame = CkmeFrame::EgoRelativeX;
  CkmeOutput output = CkmeOutput::ResidualCv;
  CkmeContext context = CkmeContext::Paper;
  double dt = 0.1;  // [s]

  static ContextSpec of(const CkmeModel& m) { return {m.frame, m.output, m.context, m.dt}; }
  int contextDim(int i) const { return 2 * (i + 1) + (context == CkmeContext::Paper ? 0 : 2); }
  Eigen::Vector2d origin(double ego_px0) const {
    return {frame == CkmeFrame::EgoRelativeX ? ego_px0 : 0.0, 0.0};
  }
};

// Constant-velocity position of an obstacle i steps ahead (the NMPC prediction).
Eigen::Vector2d constantVelocityPosition(const State& obstacle0, int i, double dt);

// z_i from ego positions p(0..i-1) (columns of ego_xy, world frame; at least i columns).
void buildContext(const ContextSpec& spec, int i, const Eigen::Ref<const Eigen::Matrix2Xd>& ego_xy,
                  const State& obstacle0, Eigen::Ref<Eigen::VectorXd> z);

// World position that the CKME's output at step i is added to.
Eigen::Vector2d predictionBase(const ContextSpec& spec, int i, double ego_px0,
                               const State& obstacle0);

// Output row for a dataset: the observed obstacle position at step i, in the model's form.
inline Eigen::Vector2d outputRow(const ContextSpec& spec, int i, double ego_px0,
                                 const State& obstacle0, const Eigen::Vector2d& obstacle_xy_i) {
  return obstacle_xy_i - predictionBase(spec, i, ego_px0, obstacle0);
}

}  // namespace drcmpc
