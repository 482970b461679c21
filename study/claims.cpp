#include "study/claims.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "study/stats.h"
#include "study/text_format.h"

namespace drcmpc {
namespace {

std::string eps(double e) { return formatted("%g", e); }

std::string drName(double e) { return "drcmpc-e" + eps(e); }

ClaimResult result(const char* id, const char* claim, bool holds, std::string evidence) {
  return {id, claim, std::move(evidence), holds ? Verdict::Holds : Verdict::DoesNotHold};
}

ClaimResult notEvaluated(const char* id, const char* claim, std::string why) {
  return {id, claim, std::move(why), Verdict::NotEvaluated};
}

bool monteCarlo(const RunRow& r) { return !r.nominal() && !r.ns_sweep && !r.failed; }

// The nominal run of a setting in a scenario, if it ran and did not fail.
const RunRow* nominalRow(const std::vector<RunRow>& rows, const std::string& scenario,
                         const std::string& setting) {
  for (const RunRow& r : rows)
    if (r.nominal() && r.scenario == scenario && r.setting == setting && !r.failed) return &r;
  return nullptr;
}

std::string distanceText(const char* who, const RunRow& r) {
  return formatted("%s %.3f m%s", who, r.min_distance_any.value_or(NAN),
                   r.violation ? " (violation)" : "");
}

double laneChange(const RunRow& r) {
  return r.lane_change_t.value_or(std::numeric_limits<double>::infinity());
}

std::string laneText(const char* who, const RunRow& r) {
  return r.lane_change_t ? formatted("%s %.2f s", who, *r.lane_change_t)
                         : formatted("%s never", who);
}

void scenarioOne(const StudyConfig& c, const std::vector<RunRow>& rows,
                 std::vector<ClaimResult>& out) {
  const char* c1a = "Scenario I: NMPC collides";
  const char* c1b = "Scenario I: CMPC barely avoids";
  const char* c1c = "Scenario I: DRCMPC avoids with the largest margin";
  const char* c1d = "Scenario I: DRCMPC starts its lane change earliest";
  const StudyScenario* s = c.scenarioByLabel("I");
  const std::optional<double> fe = c.figureEpsilon();
  const RunRow* n = s ? nominalRow(rows, s->scenario.name, "nmpc") : nullptr;
  const RunRow* m = s ? nominalRow(rows, s->scenario.name, "cmpc") : nullptr;
  const RunRow* d = s && fe ? nominalRow(rows, s->scenario.name, drName(*fe)) : nullptr;
  if (!n || !m || !d) {
    const std::string why =
        "needs the nominal runs of NMPC, CMPC and DRCMPC in a scenario labelled I";
    const std::pair<const char*, const char*> parts[] = {
        {"1a", c1a}, {"1b", c1b}, {"1c", c1c}, {"1d", c1d}};
    for (const auto& [id, claim] : parts) out.push_back(notEvaluated(id, claim, why));
    return;
  }
  const double th = std::sqrt(n->d_safe);
  const std::string setting =
      formatted(" (behaviour %s, sqrt(d_safe) = %.3f m)", n->behavior.c_str(), th);
  out.push_back(result("1a", c1a, n->violation, distanceText("NMPC min distance", *n) + setting));
  const double margin = m->min_distance_any.value_or(NAN) - th;
  out.push_back(result("1b", c1b, !m->violation && margin < kBarelyMargin,
                       distanceText("CMPC min distance", *m) +
                           formatted(", margin %.3f m (barely: < %.2f m)", margin, kBarelyMargin)));
  const double dd = d->min_distance_any.value_or(NAN);
  std::string others;
  for (double e : c.epsilons)
    if (const RunRow* r = nominalRow(rows, s->scenario.name, drName(e)))
      others +=
          formatted("%s%g: %.3f", others.empty() ? "" : ", ", e, r->min_distance_any.value_or(NAN));
  out.push_back(result(
      "1c", c1c,
      !d->violation && dd > n->min_distance_any.value_or(NAN) &&
          dd > m->min_distance_any.value_or(NAN),
      formatted("DRCMPC (eps %g) %.3f m%s vs NMPC %.3f m, CMPC %.3f m; DRCMPC by epsilon: %s", *fe,
                dd, d->violation ? " (violation)" : "", n->min_distance_any.value_or(NAN),
                m->min_distance_any.value_or(NAN), others.c_str())));
  out.push_back(result("1d", c1d,
                       laneChange(*d) < laneChange(*n) && laneChange(*d) < laneChange(*m),
                       laneText("lane change starts (|dy| >= 0.05 m): DRCMPC", *d) + ", " +
                           laneText("NMPC", *n) + ", " + laneText("CMPC", *m)));
}

void scenarioTwo(const StudyConfig& c, const std::vector<RunRow>& rows,
                 std::vector<ClaimResult>& out) {
  const char* c2a = "Scenario II: NMPC collides";
  const char* c2b = "Scenario II: DRCMPC does not collide";
  const StudyScenario* s = c.scenarioByLabel("II");
  const std::optional<double> fe = c.figureEpsilon();
  const RunRow* n = s ? nominalRow(rows, s->scenario.name, "nmpc") : nullptr;
  const RunRow* d = s && fe ? nominalRow(rows, s->scenario.name, drName(*fe)) : nullptr;
  if (!n || !d) {
    const std::string why = "needs the nominal runs of NMPC and DRCMPC in a scenario labelled II";
    out.push_back(notEvaluated("2a", c2a, why));
    out.push_back(notEvaluated("2b", c2b, why));
    return;
  }
  out.push_back(result("2a", c2a, n->violation,
                       distanceText("NMPC closest obstacle", *n) +
                           formatted(" (behaviour %s, sqrt(d_safe) = %.3f m)", n->behavior.c_str(),
                                     std::sqrt(n->d_safe))));
  std::string all;
  for (double e : c.epsilons)
    if (const RunRow* r = nominalRow(rows, s->scenario.name, drName(e)))
      all += formatted("%s%g: %.3f%s", all.empty() ? "" : ", ", e,
                       r->min_distance_any.value_or(NAN), r->violation ? " (violation)" : "");
  out.push_back(
      result("2b", c2b, !d->violation,
             distanceText(formatted("DRCMPC (eps %g) closest obstacle", *fe).c_str(), *d) +
                 "; by epsilon: " + all));
}

// Per-run closest distances of a setting in a scenario (and behaviour, unless empty).
std::vector<double> distances(const std::vector<RunRow>& rows, const std::string& scenario,
                              const std::string& behavior, const std::string& setting) {
  std::vector<double> v;
  for (const RunRow& r : rows)
    if (monteCarlo(r) && r.scenario == scenario && r.setting == setting &&
        (behavior.empty() || r.behavior == behavior) && r.min_distance_any)
      v.push_back(*r.min_distance_any);
  return v;
}

void monteCarloClaims(const StudyConfig& c, const std::vector<RunRow>& rows,
                      std::vector<ClaimResult>& out) {
  // 3a: medians against epsilon per (scenario, behaviour).
  {
    const char* claim = "Monte Carlo: minimum distance grows with epsilon";
    int groups = 0, passing = 0;
    std::string ev;
    for (const StudyScenario& s : c.scenarios)
      for (ObstacleBehavior b : c.behaviors) {
        std::vector<double> e, m;
        for (double x : c.epsilons) {
          const auto v = distances(rows, s.scenario.name, toString(b), drName(x));
          if (v.empty()) continue;
          e.push_back(x);
          m.push_back(median(v));
        }
        if (e.size() < 2) continue;
        ++groups;
        const double rho = spearman(e, m);
        const bool ok = rho >= kRankCorrelation && m.back() > m.front();
        passing += ok;
        std::string meds;
        for (size_t k = 0; k < e.size(); ++k) meds += formatted("%s%.3f", k ? " " : "", m[k]);
        ev += formatted("%s%s/%s: medians %s (rho %.2f)%s", ev.empty() ? "" : "; ", s.label.c_str(),
                        toString(b), meds.c_str(), rho, ok ? "" : " x");
      }
    if (groups == 0)
      out.push_back(notEvaluated("3a", claim, "needs Monte Carlo runs of DRCMPC at two epsilons"));
    else
      out.push_back(result(
          "3a", claim, passing == groups,
          formatted("%d of %d (scenario, behaviour) groups, epsilon ascending: ", passing, groups) +
              ev));
  }
  // 3b and 3c: NMPC's and CMPC's medians against the threshold, per scenario.
  {
    const char* c3b = "Monte Carlo: NMPC hovers around the threshold";
    const char* c3c = "Monte Carlo: CMPC slightly above the threshold";
    int n_b = 0, ok_b = 0, n_c = 0, ok_c = 0;
    std::string ev_b, ev_c;
    for (const StudyScenario& s : c.scenarios) {
      const double th = std::sqrt(s.scenario.d_safe);
      const auto nv = distances(rows, s.scenario.name, "", "nmpc");
      const auto cv = distances(rows, s.scenario.name, "", "cmpc");
      if (!nv.empty()) {
        ++n_b;
        const double mn = median(nv);
        int viol = 0;
        for (const RunRow& r : rows)
          if (monteCarlo(r) && r.scenario == s.scenario.name && r.setting == "nmpc")
            viol += r.violation;
        const bool ok = std::abs(mn - th) <= kHoverBand;
        ok_b += ok;
        ev_b += formatted("%s%s: median %.3f m vs %.3f m (band +-%.2f), %d of %zu runs violate",
                          ev_b.empty() ? "" : "; ", s.label.c_str(), mn, th, kHoverBand, viol,
                          nv.size());
      }
      if (!cv.empty() && !nv.empty()) {
        ++n_c;
        const double mc = median(cv), mn = median(nv);
        const bool ok = mc > th && mc >= mn && mc - th <= kSlightlyAbove;
        ok_c += ok;
        ev_c += formatted(
            "%s%s: CMPC median %.3f m, NMPC %.3f m, threshold %.3f m (slightly: <= +%.2f)",
            ev_c.empty() ? "" : "; ", s.label.c_str(), mc, mn, th, kSlightlyAbove);
      }
    }
    if (n_b == 0)
      out.push_back(notEvaluated("3b", c3b, "needs Monte Carlo runs of NMPC"));
    else
      out.push_back(result("3b", c3b, ok_b == n_b, ev_b));
    if (n_c == 0)
      out.push_back(notEvaluated("3c", c3c, "needs Monte Carlo runs of NMPC and CMPC"));
    else
      out.push_back(result("3c", c3c, ok_c == n_c, ev_c));
  }
}

void mmdClaim(const StudyConfig& c, const std::vector<MmdRow>& mmd, std::vector<ClaimResult>& out) {
  const char* claim = "MMD: same-behaviour sets far closer than different-behaviour sets";
  int n = 0, ok = 0;
  std::string ev;
  for (const StudyScenario& s : c.scenarios) {
    double same = -1.0, cross = std::numeric_limits<double>::infinity();
    for (const MmdRow& m : mmd) {
      if (m.scenario != s.scenario.name) continue;
      if (m.behavior_a == m.behavior_b)
        same = std::max(same, m.estimate.mmd_biased);
      else
        cross = std::min(cross, m.estimate.mmd_biased);
    }
    if (same < 0.0 || !std::isfinite(cross)) continue;
    ++n;
    const double ratio = same > 0.0 ? cross / same : std::numeric_limits<double>::infinity();
    ok += ratio >= kFarRatio;
    ev += formatted("%s%s: largest same %.4f, smallest different %.4f, ratio %.1f (far: >= %.0f)",
                    ev.empty() ? "" : "; ", s.label.c_str(), same, cross, ratio, kFarRatio);
  }
  if (n == 0)
    out.push_back(
        notEvaluated("4", claim, "needs an MMD table with same- and different-behaviour pairs"));
  else
    out.push_back(result("4", claim, ok == n, ev));
}

std::vector<double> stepTimes(const std::vector<RunRow>& rows, const std::string& scenario,
                              const std::string& setting, bool sweep) {
  std::vector<double> v;
  for (const RunRow& r : rows)
    if (!r.failed && !r.nominal() && r.ns_sweep == sweep && r.setting == setting &&
        (scenario.empty() || r.scenario == scenario))
      v.insert(v.end(), r.solve_ms_steps.begin(), r.solve_ms_steps.end());
  return v;
}

void computationClaims(const StudyConfig& c, const std::vector<RunRow>& rows,
                       std::vector<ClaimResult>& out) {
  const char* c5a = "Computation: DRCMPC costs more than NMPC and CMPC";
  const char* c5b = "Computation: DRCMPC's cost grows with epsilon";
  const char* c5c = "Computation: DRCMPC's cost grows roughly linearly in N_s";
  int n_a = 0, ok_a = 0, n_b = 0, ok_b = 0;
  std::string ev_a, ev_b;
  for (const StudyScenario& s : c.scenarios) {
    const auto nv = stepTimes(rows, s.scenario.name, "nmpc", false);
    const auto cv = stepTimes(rows, s.scenario.name, "cmpc", false);
    std::vector<double> e, m;
    int deadline = 0, steps = 0;
    for (double x : c.epsilons) {
      const auto v = stepTimes(rows, s.scenario.name, drName(x), false);
      if (v.empty()) continue;
      e.push_back(x);
      m.push_back(median(v));
      for (const RunRow& r : rows)
        if (!r.failed && !r.nominal() && !r.ns_sweep && r.scenario == s.scenario.name &&
            r.setting == drName(x)) {
          deadline += r.deadline_steps;
          steps += static_cast<int>(r.solve_ms_steps.size());
        }
    }
    if (e.empty()) continue;
    std::string meds;
    for (size_t k = 0; k < e.size(); ++k)
      meds += formatted("%s%g: %.1f", k ? ", " : "", e[k], m[k]);
    if (!nv.empty() || !cv.empty()) {
      ++n_a;
      const double base = std::max(nv.empty() ? 0.0 : median(nv), cv.empty() ? 0.0 : median(cv));
      const bool ok = *std::min_element(m.begin(), m.end()) > base;
      ok_a += ok;
      ev_a +=
          formatted("%s%s: median ms/step NMPC %s, CMPC %s, DRCMPC %s", ev_a.empty() ? "" : "; ",
                    s.label.c_str(), nv.empty() ? "-" : formatted("%.1f", median(nv)).c_str(),
                    cv.empty() ? "-" : formatted("%.1f", median(cv)).c_str(), meds.c_str());
    }
    if (e.size() >= 2) {
      ++n_b;
      const double rho = spearman(e, m);
      ok_b += rho >= kRankCorrelation;
      ev_b += formatted(
          "%s%s: rho %.2f over epsilon (%s ms); %d of %d DRCMPC steps hit the solver "
          "deadline",
          ev_b.empty() ? "" : "; ", s.label.c_str(), rho, meds.c_str(), deadline, steps);
    }
  }
  if (n_a == 0)
    out.push_back(notEvaluated("5a", c5a, "needs Monte Carlo runs of DRCMPC and NMPC or CMPC"));
  else
    out.push_back(result("5a", c5a, ok_a == n_a, ev_a));
  if (n_b == 0)
    out.push_back(notEvaluated("5b", c5b, "needs Monte Carlo runs of DRCMPC at two epsilons"));
  else
    out.push_back(result("5b", c5b, ok_b == n_b, ev_b));

  std::vector<double> ns, med;
  for (int n : c.ns_sweep.samples) {
    PlannerSetting p{PlannerKind::Drcmpc, c.ns_sweep.epsilon, n};
    const auto v = stepTimes(rows, "", p.name(), true);
    if (v.empty()) continue;
    ns.push_back(n);
    med.push_back(median(v));
  }
  if (ns.size() < 3) {
    out.push_back(notEvaluated(
        "5c", c5c,
        "this study has no N_s sweep with 3 or more N_s values; bench/plan_bench measures solve "
        "time against N_s (docs/benchmarks.md)"));
    return;
  }
  const LinearFit f = linearFit(ns, med);
  std::vector<double> lx, ly;
  for (size_t k = 0; k < ns.size(); ++k) {
    lx.push_back(std::log(ns[k]));
    ly.push_back(std::log(std::max(med[k], 1e-9)));
  }
  const double loglog = linearFit(lx, ly).slope;
  std::string pts;
  for (size_t k = 0; k < ns.size(); ++k)
    pts += formatted("%s%g: %.1f", k ? ", " : "", ns[k], med[k]);
  out.push_back(
      result("5c", c5c, f.r2 >= kLinearR2 && f.slope > 0.0,
             formatted("median ms/step by N_s (fixture models) %s; line fit slope %.3f ms per "
                       "sample, R^2 %.3f (linear: >= %.2f); log-log slope %.2f",
                       pts.c_str(), f.slope, f.r2, kLinearR2, loglog)));
}

}  // namespace

const char* toString(Verdict v) {
  switch (v) {
    case Verdict::Holds:
      return "holds";
    case Verdict::DoesNotHold:
      return "does not hold";
    case Verdict::NotEvaluated:
      return "not evaluated";
  }
  return "not evaluated";
}

// The study's goal for the calibrated radius (docs/robustness.md): no violation in any neutral
// or cooperative cell, fewer than NMPC in every adversarial cell.
void calibratedRadiusClaim(const StudyConfig& c, const std::vector<RunRow>& rows,
                           std::vector<ClaimResult>& out) {
  const char* claim =
      "Calibrated radius: DRCMPC never violates with neutral or cooperative obstacles, and "
      "less often than NMPC with adversarial ones";
  if (!c.epsilon_model) {
    out.push_back(notEvaluated("6a", claim, "needs Monte Carlo runs at epsilon \"model\""));
    return;
  }
  int cells = 0, passing = 0;
  std::string ev;
  for (const StudyScenario& s : c.scenarios)
    for (ObstacleBehavior b : c.behaviors) {
      int dr = 0, nm = 0, n_dr = 0, n_nm = 0;
      for (const RunRow& r : rows) {
        if (!monteCarlo(r) || r.scenario != s.scenario.name || r.behavior != toString(b)) continue;
        if (r.setting == "drcmpc-emodel") {
          ++n_dr;
          dr += r.violation;
        } else if (r.setting == "nmpc") {
          ++n_nm;
          nm += r.violation;
        }
      }
      if (n_dr == 0) continue;
      ++cells;
      const bool adversarial = b == ObstacleBehavior::Adversarial;
      const bool ok = adversarial ? (n_nm > 0 && dr < nm) : dr == 0;
      passing += ok;
      ev += formatted("%s%s/%s: %d of %d runs violate (NMPC %d of %d)%s", ev.empty() ? "" : "; ",
                      s.label.c_str(), toString(b), dr, n_dr, nm, n_nm, ok ? "" : " x");
    }
  if (cells == 0)
    out.push_back(notEvaluated("6a", claim, "needs Monte Carlo runs at epsilon \"model\""));
  else
    out.push_back(
        result("6a", claim, passing == cells, formatted("%d of %d cells: ", passing, cells) + ev));
}

namespace {

// Whether the ego got ahead of every obstacle that started ahead of it, at some step of the run.
bool passesEveryObstacle(const RunRow& r) {
  for (const std::vector<Eigen::Vector2d>& path : r.obstacle_paths) {
    if (path.empty() || path[0].x() <= r.ego_path[0].x()) continue;
    bool passed = false;
    for (size_t k = 0; k < std::min(path.size(), r.ego_path.size()) && !passed; ++k)
      passed = r.ego_path[k].x() > path[k].x();
    if (!passed) return false;
  }
  return true;
}

// The study's goal that robustness does not freeze the ego (docs/robustness.md): in Scenario I,
// no DRCMPC Monte Carlo run, at any radius, stays behind the obstacle for its whole episode.
void getsPastClaim(const StudyConfig& c, const std::vector<RunRow>& rows,
                   std::vector<ClaimResult>& out) {
  const char* claim =
      "Scenario I: no DRCMPC Monte Carlo run stays behind the obstacle for its whole episode";
  const StudyScenario* s = c.scenarioByLabel("I");
  int runs = 0, behind = 0;
  std::map<std::string, int> behind_by;  // setting/behaviour -> runs that stayed behind
  for (const RunRow& r : rows) {
    if (!s || !monteCarlo(r) || r.scenario != s->scenario.name || r.planner != "drcmpc" ||
        r.ego_path.empty())
      continue;
    ++runs;
    if (!passesEveryObstacle(r)) {
      ++behind;
      ++behind_by[r.setting + "/" + r.behavior];
    }
  }
  if (runs == 0) {
    out.push_back(notEvaluated("6b", claim, "needs Monte Carlo runs of DRCMPC with their paths"));
    return;
  }
  std::string ev = formatted("%d of %d runs stay behind", behind, runs);
  for (const auto& [group, n] : behind_by)
    ev += formatted("%s %s: %d", group == behind_by.begin()->first ? ":" : ";", group.c_str(), n);
  out.push_back(result("6b", claim, behind == 0, ev));
}

}  // namespace

void claimsOnOneSupport(const StudyConfig& c, const std::vector<RunRow>& rows,
                        std::vector<ClaimResult>& out) {
  scenarioOne(c, rows, out);
  scenarioTwo(c, rows, out);
  monteCarloClaims(c, rows, out);
  calibratedRadiusClaim(c, rows, out);
  getsPastClaim(c, rows, out);
}

// The rows as the claims see them on one support: NMPC, CMPC and that support's DRCMPC rows,
// under the samples' setting names ("drcmpc-reach-e0.1" reads as "drcmpc-e0.1").
std::vector<RunRow> rowsOnSupport(const std::vector<RunRow>& rows, DrSupport support) {
  const std::string reach = "drcmpc-reach";
  std::vector<RunRow> out;
  for (const RunRow& r : rows) {
    const bool is_reach = r.setting.rfind(reach, 0) == 0;
    if (r.planner == "drcmpc" && is_reach != (support == DrSupport::Reachable)) continue;
    out.push_back(r);
    if (is_reach) out.back().setting = "drcmpc" + r.setting.substr(reach.size());
  }
  return out;
}

std::vector<ClaimResult> evaluateClaims(const StudyConfig& c, const std::vector<RunRow>& rows,
                                        const std::vector<MmdRow>& mmd) {
  std::vector<ClaimResult> out;
  if (c.supports.size() == 1 && c.supports[0] == DrSupport::Samples) {
    claimsOnOneSupport(c, rows, out);
  } else {
    // Claims 1-3 and 6 once per support, their ids marked with it ("3a [reachable]").
    for (DrSupport support : c.supports) {
      const size_t first = out.size();
      claimsOnOneSupport(c, rowsOnSupport(rows, support), out);
      for (size_t k = first; k < out.size(); ++k)
        out[k].id += std::string(" [") + toString(support) + "]";
    }
  }
  mmdClaim(c, mmd, out);
  computationClaims(c, rowsOnSupport(rows, DrSupport::Samples), out);
  return out;
}

}  // namespace drcmpc
