#include "core/sim/episode.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace drcmpc {

double quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const double pos = q * static_cast<double>(values.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (pos - static_cast<double>(lo)) * (values[hi] - values[lo]);
}

EpisodeSummary summarizeEpisode(const std::vector<StepRecord>& steps,
                                const std::vector<State>& final_states, double d_safe, double dt) {
  EpisodeSummary s;
  s.steps = static_cast<int>(steps.size());
  s.final_states = final_states;
  const size_t n_obs = final_states.empty() ? 0 : final_states.size() - 1;
  s.min_distance.assign(n_obs, std::numeric_limits<double>::infinity());
  s.first_violation_t.assign(n_obs, std::nullopt);
  const double threshold = std::sqrt(d_safe) - kViolationTolerance;
  auto visit = [&](const std::vector<State>& x, double t) {
    for (size_t o = 0; o < n_obs && o + 1 < x.size(); ++o) {
      const double d = (x[0].head<2>() - x[o + 1].head<2>()).norm();
      s.min_distance[o] = std::min(s.min_distance[o], d);
      if (d < threshold && !s.first_violation_t[o]) s.first_violation_t[o] = t;
    }
  };
  std::vector<double> solve_ms, iterations;
  for (const StepRecord& r : steps) {
    visit(r.states, r.t);
    ++s.statuses[toString(r.response.status)];
    solve_ms.push_back(r.response.solve_ms);
    iterations.push_back(r.response.iterations);
  }
  visit(final_states, static_cast<double>(steps.size()) * dt);
  for (const auto& v : s.first_violation_t) s.violation = s.violation || v.has_value();
  s.solve_ms_median = quantile(solve_ms, 0.5);
  s.solve_ms_p90 = quantile(solve_ms, 0.9);
  s.solve_ms_max = solve_ms.empty() ? 0.0 : *std::max_element(solve_ms.begin(), solve_ms.end());
  s.iterations_median = quantile(iterations, 0.5);
  return s;
}

}  // namespace drcmpc
