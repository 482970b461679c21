#include "study/mmd_table.h"

#include <map>

#include "core/predict/rbf_kernel.h"

namespace drcmpc {

Eigen::VectorXd trajectoryFeature(const RunRow& r) {
  size_t len = 0;
  for (const auto& p : r.obstacle_paths) len += 2 * p.size();
  Eigen::VectorXd f(static_cast<Eigen::Index>(len));
  Eigen::Index n = 0;
  for (const auto& p : r.obstacle_paths)
    for (const Eigen::Vector2d& q : p) {
      f[n++] = q[0] - p.front()[0];
      f[n++] = q[1];
    }
  return f;
}

std::vector<MmdRow> mmdTable(const StudyConfig& c, const std::vector<RunRow>& rows) {
  std::string planners;
  for (const std::string& p : c.mmd_planners) planners += (planners.empty() ? "" : "+") + p;
  std::vector<MmdRow> out;
  for (const StudyScenario& s : c.scenarios) {
    // halves[behaviour][0 or 1]: feature vectors of the even and odd run indices.
    std::map<std::string, std::vector<Eigen::VectorXd>[2]> halves;
    std::vector<Eigen::VectorXd> pooled;
    Eigen::Index dim = -1;
    for (const RunRow& r : rows) {
      if (r.scenario != s.scenario.name || r.failed || r.nominal() || r.nsSweep()) continue;
      bool wanted = false;
      for (const std::string& p : c.mmd_planners) wanted = wanted || p == r.setting.name();
      if (!wanted) continue;
      const Eigen::VectorXd f = trajectoryFeature(r);
      if (dim >= 0 && f.size() != dim) continue;  // a shorter episode cannot be compared
      dim = f.size();
      halves[r.behavior][r.run % 2].push_back(f);
      pooled.push_back(f);
    }
    if (pooled.size() < 2) continue;
    Eigen::MatrixXd all(static_cast<Eigen::Index>(pooled.size()), dim);
    for (size_t k = 0; k < pooled.size(); ++k) all.row(static_cast<Eigen::Index>(k)) = pooled[k];
    const double l = medianHeuristicLengthScale(all);
    auto matrix = [&](const std::vector<Eigen::VectorXd>& v) {
      Eigen::MatrixXd m(static_cast<Eigen::Index>(v.size()), dim);
      for (size_t k = 0; k < v.size(); ++k) m.row(static_cast<Eigen::Index>(k)) = v[k];
      return m;
    };
    std::vector<std::pair<size_t, size_t>> pairs;
    for (size_t a = 0; a < c.behaviors.size(); ++a) pairs.push_back({a, a});
    for (size_t a = 0; a < c.behaviors.size(); ++a)
      for (size_t b = a + 1; b < c.behaviors.size(); ++b) pairs.push_back({a, b});
    for (const auto& [a, b] : pairs) {
      const std::string na = toString(c.behaviors[a]), nb = toString(c.behaviors[b]);
      const auto& xa = halves[na][0];
      const auto& yb = halves[nb][1];
      if (xa.empty() || yb.empty()) continue;
      MmdRow row;
      row.scenario_label = s.label;
      row.scenario = s.scenario.name;
      row.behavior_a = na;
      row.behavior_b = nb;
      row.estimate = empiricalMmd(matrix(xa), matrix(yb), l);
      row.planners = planners;
      out.push_back(row);
    }
  }
  return out;
}

}  // namespace drcmpc
