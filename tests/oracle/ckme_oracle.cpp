#include "ckme_oracle.h"

#include <cmath>

namespace drcmpc::oracle {

Eigen::MatrixXd rbfGram(const Eigen::MatrixXd& X, double length) {
  const Eigen::Index m = X.rows();
  Eigen::MatrixXd K(m, m);
  for (Eigen::Index a = 0; a < m; ++a)
    for (Eigen::Index b = 0; b < m; ++b)
      K(a, b) = std::exp(-(X.row(a) - X.row(b)).squaredNorm() / (2.0 * length * length));
  return K;
}

Eigen::VectorXd ckmeContext(const CkmeModel& model, int i, const std::vector<State>& ego,
                            const State& obstacle) {
  const Eigen::Vector2d o(model.frame == CkmeFrame::EgoRelativeX ? ego[0][0] : 0.0, 0.0);
  const bool velocity = model.context == CkmeContext::PaperObstacleVelocity;
  Eigen::VectorXd z(2 * (i + 1) + (velocity ? 2 : 0));
  const Eigen::Vector2d p0 = ego[0].head<2>();
  z.segment<2>(0) = p0 - o;
  for (int k = 1; k < i; ++k) z.segment<2>(2 * k) = ego[static_cast<size_t>(k)].head<2>() - p0;
  z.segment<2>(2 * i) = obstacle.head<2>() - o;
  if (velocity)
    z.segment<2>(2 * i + 2) =
        obstacle[3] * Eigen::Vector2d(std::cos(obstacle[2]), std::sin(obstacle[2]));
  return z;
}

Eigen::VectorXd ckmeWeights(const CkmeModel& model, int i, const Eigen::VectorXd& z) {
  const CkmeStepData& st = model.steps[static_cast<size_t>(i - 1)];
  const Eigen::Index n = st.Z.rows();
  Eigen::MatrixXd A = rbfGram(st.Z, st.input_length_scale);
  A.diagonal().array() += static_cast<double>(n) * model.lambda;
  Eigen::VectorXd k(n);
  for (Eigen::Index j = 0; j < n; ++j)
    k[j] = std::exp(-(st.Z.row(j).transpose() - z).squaredNorm() /
                    (2.0 * st.input_length_scale * st.input_length_scale));
  return A.ldlt().solve(k);
}

Eigen::Vector2d ckmeBase(const CkmeModel& model, int i, const State& ego0, const State& ob) {
  if (model.output == CkmeOutput::ResidualCv)
    return ob.head<2>() + i * model.dt * ob[3] * Eigen::Vector2d(std::cos(ob[2]), std::sin(ob[2]));
  return {model.frame == CkmeFrame::EgoRelativeX ? ego0[0] : 0.0, 0.0};
}

}  // namespace drcmpc::oracle
