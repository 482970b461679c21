#include "trainer/dataset.h"

namespace drcmpc {

StepDataset buildStepDataset(const ContextSpec& spec, int i,
                             const std::vector<InteractionEpisode>& episodes) {
  size_t pairs = 0;
  for (const auto& e : episodes)
    if (e.ego.size() > static_cast<size_t>(i)) pairs += e.ego.size() - static_cast<size_t>(i);
  StepDataset d;
  d.Z.resize(static_cast<Eigen::Index>(pairs), spec.contextDim(i));
  d.P.resize(static_cast<Eigen::Index>(pairs), 2);
  Eigen::Index row = 0;
  Eigen::Matrix2Xd ego_xy(2, i);
  Eigen::VectorXd z(spec.contextDim(i));
  for (const auto& e : episodes) {
    for (size_t t = 0; t + static_cast<size_t>(i) < e.ego.size(); ++t) {
      for (int k = 0; k < i; ++k) ego_xy.col(k) = e.ego[t + static_cast<size_t>(k)].head<2>();
      buildContext(spec, i, ego_xy, e.obstacle[t], z);
      d.Z.row(row) = z.transpose();
      d.P.row(row) = outputRow(spec, i, e.ego[t][kPx], e.obstacle[t],
                               e.obstacle[t + static_cast<size_t>(i)].head<2>())
                         .transpose();
      ++row;
    }
  }
  return d;
}

}  // namespace drcmpc
