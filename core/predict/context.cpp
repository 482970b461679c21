#include "core/predict/context.h"

#include <cmath>

namespace drcmpc {

Eigen::Vector2d constantVelocityPosition(const State& obs, int i, double dt) {
  const double d = i * dt * obs[kV];
  return {obs[kPx] + d * std::cos(obs[kTheta]), obs[kPy] + d * std::sin(obs[kTheta])};
}

void buildContext(const ContextSpec& spec, int i, const Eigen::Ref<const Eigen::Matrix2Xd>& ego_xy,
                  const State& obs, Eigen::Ref<Eigen::VectorXd> z) {
  const Eigen::Vector2d o = spec.origin(ego_xy(0, 0));
  const Eigen::Vector2d p0 = ego_xy.col(0);
  z.segment<2>(0) = p0 - o;
  for (int k = 1; k < i; ++k) z.segment<2>(2 * k) = ego_xy.col(k) - p0;
  z.segment<2>(2 * i) = obs.head<2>() - o;
  if (spec.context == CkmeContext::PaperObstacleVelocity)
    z.segment<2>(2 * i + 2) << obs[kV] * std::cos(obs[kTheta]), obs[kV] * std::sin(obs[kTheta]);
}

Eigen::Vector2d predictionBase(const ContextSpec& spec, int i, double ego_px0, const State& obs) {
  return spec.output == CkmeOutput::ResidualCv ? constantVelocityPosition(obs, i, spec.dt)
                                               : spec.origin(ego_px0);
}

}  // namespace drcmpc
