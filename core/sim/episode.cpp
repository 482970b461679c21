#include "core/sim/episode.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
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
                                const std::vector<State>& final_states,
                                double squared_safe_distance, double dt) {
  EpisodeSummary s;
  s.steps = static_cast<int>(steps.size());
  s.final_states = final_states;
  const size_t n_obs = final_states.empty() ? 0 : final_states.size() - 1;
  s.min_distance.assign(n_obs, std::numeric_limits<double>::infinity());
  s.first_violation_t.assign(n_obs, std::nullopt);
  const double threshold = std::sqrt(squared_safe_distance) - kViolationTolerance;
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

namespace {

// printf into a std::string (the table's columns are printf widths).
template <typename... T>
void appendf(std::string& out, const char* format, T... values) {
  const int n = std::snprintf(nullptr, 0, format, values...);
  if (n <= 0) return;
  std::string buf(static_cast<size_t>(n) + 1, '\0');
  std::snprintf(buf.data(), buf.size(), format, values...);
  out.append(buf.data(), static_cast<size_t>(n));
}

}  // namespace

std::string episodeSummaryText(const Episode& e) {
  const EpisodeSummary& s = e.summary;
  std::string out;
  appendf(out, "scenario %s, planner %s, %d steps, seed %llu\n", e.scenario.c_str(),
          e.planner.c_str(), s.steps, static_cast<unsigned long long>(e.seed));
  appendf(out, "%-14s %-18s %12s %12s %18s\n", "obstacle", "behaviour", "min dist [m]",
          "sqrt(d_safe)", "first below at [s]");
  for (size_t o = 0; o < s.min_distance.size(); ++o) {
    char first[32] = "never";
    if (s.first_violation_t[o]) std::snprintf(first, sizeof first, "%.1f", *s.first_violation_t[o]);
    appendf(out, "%-14s %-18s %12.3f %12.3f %18s\n", e.agent_ids[o + 1].c_str(),
            e.behaviors[o].c_str(), s.min_distance[o], std::sqrt(e.d_safe), first);
  }
  out += "statuses:";
  for (const auto& [status, n] : s.statuses) appendf(out, " %s=%d", status.c_str(), n);
  appendf(out, "\nsolve time [ms]: median %.2f, p90 %.2f, max %.2f; iterations median %.0f\n",
          s.solve_ms_median, s.solve_ms_p90, s.solve_ms_max, s.iterations_median);
  appendf(out, "violation: %s\n", s.violation ? "yes" : "no");
  return out;
}

}  // namespace drcmpc
