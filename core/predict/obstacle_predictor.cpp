#include "core/predict/obstacle_predictor.h"

#include "core/predict/context.h"

namespace drcmpc {

Eigen::Vector2d ConstantVelocityPredictor::mean(int i, const Eigen::Ref<const Eigen::VectorXd>&,
                                                Eigen::MatrixXd* dq) const {
  if (dq) dq->resize(2, 0);
  return constantVelocityPosition(obstacle0_, i, dt_);
}

}  // namespace drcmpc
