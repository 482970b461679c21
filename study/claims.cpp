#include "study/claims.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "study/stats.h"
#include "study/text_format.h"

namespace drcmpc {
namespace {

ClaimResult result(const char* id, const char* claim, bool holds, std::string evidence) {
  ClaimResult r;
  r.id = id;
  r.claim = claim;
  r.evidence = std::move(evidence);
  r.verdict = holds ? Verdict::Holds : Verdict::DoesNotHold;
  return r;
}

ClaimResult notEvaluated(const char* id, const char* claim, std::string why) {
  ClaimResult r = result(id, claim, false, std::move(why));
  r.verdict = Verdict::NotEvaluated;
  return r;
}

// A claim judged group by group (a (scenario, behaviour) cell, a scenario, a run): it holds when
// it holds in every group that has the data, and is not evaluated when no group has. The groups'
// evidence texts are joined by "; ".
class GroupTally {
 public:
  void add(bool holds, const std::string& evidence = "") {
    ++groups_;
    holding_ += holds;
    if (evidence.empty()) return;
    if (!evidence_.empty()) evidence_ += "; ";
    evidence_ += evidence;
  }
  int groups() const { return groups_; }
  int holding() const { return holding_; }
  const std::string& evidence() const { return evidence_; }
  // "3 of 4 cells: ", to go before the groups' evidence.
  std::string counted(const char* what) const {
    return formatted("%d of %d %s: ", holding_, groups_, what);
  }
  ClaimResult judge(const char* id, const char* claim, const std::string& why_not_evaluated,
                    std::string evidence) const {
    if (groups_ == 0) return notEvaluated(id, claim, why_not_evaluated);
    return result(id, claim, holding_ == groups_, std::move(evidence));
  }
  ClaimResult judge(const char* id, const char* claim, const std::string& why_not_evaluated) const {
    return judge(id, claim, why_not_evaluated, evidence_);
  }

 private:
  int groups_ = 0, holding_ = 0;
  std::string evidence_;
};

const PlannerSetting kNmpc = PlannerSetting::baseline(PlannerKind::Nmpc);
const PlannerSetting kCmpc = PlannerSetting::baseline(PlannerKind::Cmpc);

bool monteCarlo(const RunRow& r) { return !r.nominal() && !r.nsSweep() && !r.failed; }

// The nominal run of a setting in a scenario, if it ran and did not fail.
const RunRow* nominalRow(const std::vector<RunRow>& rows, const std::string& scenario,
                         const PlannerSetting& setting) {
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

void scenarioOne(const StudyConfig& c, const std::vector<RunRow>& rows, DrSupport support,
                 std::vector<ClaimResult>& out) {
  const char* c1a = "Scenario I: NMPC collides";
  const char* c1b = "Scenario I: CMPC barely avoids";
  const char* c1c = "Scenario I: DRCMPC avoids with the largest margin";
  const char* c1d = "Scenario I: DRCMPC starts its lane change earliest";
  const StudyScenario* s = c.scenarioByLabel("I");
  const std::optional<double> fe = c.figureEpsilon();
  const RunRow* n = s ? nominalRow(rows, s->scenario.name, kNmpc) : nullptr;
  const RunRow* m = s ? nominalRow(rows, s->scenario.name, kCmpc) : nullptr;
  const RunRow* d =
      s && fe ? nominalRow(rows, s->scenario.name, PlannerSetting::drcmpc(*fe, support)) : nullptr;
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
  for (double e : c.sweepEpsilons(support))
    if (const RunRow* r = nominalRow(rows, s->scenario.name, PlannerSetting::drcmpc(e, support)))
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

void scenarioTwo(const StudyConfig& c, const std::vector<RunRow>& rows, DrSupport support,
                 std::vector<ClaimResult>& out) {
  const char* c2a = "Scenario II: NMPC collides";
  const char* c2b = "Scenario II: DRCMPC does not collide";
  const StudyScenario* s = c.scenarioByLabel("II");
  const std::optional<double> fe = c.figureEpsilon();
  const RunRow* n = s ? nominalRow(rows, s->scenario.name, kNmpc) : nullptr;
  const RunRow* d =
      s && fe ? nominalRow(rows, s->scenario.name, PlannerSetting::drcmpc(*fe, support)) : nullptr;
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
  for (double e : c.sweepEpsilons(support))
    if (const RunRow* r = nominalRow(rows, s->scenario.name, PlannerSetting::drcmpc(e, support)))
      all += formatted("%s%g: %.3f%s", all.empty() ? "" : ", ", e,
                       r->min_distance_any.value_or(NAN), r->violation ? " (violation)" : "");
  out.push_back(
      result("2b", c2b, !d->violation,
             distanceText(formatted("DRCMPC (eps %g) closest obstacle", *fe).c_str(), *d) +
                 "; by epsilon: " + all));
}

// Per-run closest distances of a setting in a scenario (and behaviour, unless empty).
std::vector<double> distances(const std::vector<RunRow>& rows, const std::string& scenario,
                              const std::string& behavior, const PlannerSetting& setting) {
  std::vector<double> v;
  for (const RunRow& r : rows)
    if (monteCarlo(r) && r.scenario == scenario && r.setting == setting &&
        (behavior.empty() || r.behavior == behavior) && r.min_distance_any)
      v.push_back(*r.min_distance_any);
  return v;
}

// Claim 3a over a sweep (DRCMPC settings in ascending epsilon): in every (scenario, behaviour)
// group, Spearman(epsilon, median) >= kRankCorrelation and the last median above the first.
ClaimResult growsWithEpsilon(const StudyConfig& c, const std::vector<RunRow>& rows,
                             const std::vector<PlannerSetting>& sweep, const char* id) {
  const char* claim = "Monte Carlo: minimum distance grows with epsilon";
  // Every epsilon's median over the same runs (common random numbers): a cell with more runs
  // (the main sweep's) contributes its first ones only.
  const int runs = commonRuns(c, sweep);
  std::vector<RunRow> common;
  for (const RunRow& r : rows)
    if (r.run < runs) common.push_back(r);
  GroupTally t;
  for (const StudyScenario& s : c.scenarios)
    for (ObstacleBehavior b : c.behaviors) {
      std::vector<double> e, m;
      for (const PlannerSetting& p : sweep) {
        const auto v = distances(common, s.scenario.name, toString(b), p);
        if (v.empty()) continue;
        e.push_back(p.epsilon.value_or(NAN));
        m.push_back(median(v));
      }
      if (e.size() < 2) continue;
      const double rho = spearman(e, m);
      const bool ok = rho >= kRankCorrelation && m.back() > m.front();
      std::string meds;
      for (size_t k = 0; k < e.size(); ++k) meds += formatted("%s%.3f", k ? " " : "", m[k]);
      t.add(ok, formatted("%s/%s: medians %s (rho %.2f)%s", s.label.c_str(), toString(b),
                          meds.c_str(), rho, ok ? "" : " x"));
    }
  return t.judge(id, claim, "needs Monte Carlo runs of DRCMPC at two epsilons",
                 t.counted("(scenario, behaviour) groups, epsilon ascending") + t.evidence());
}

void monteCarloClaims(const StudyConfig& c, const std::vector<RunRow>& rows, DrSupport support,
                      std::vector<ClaimResult>& out) {
  // 3a: medians against epsilon per (scenario, behaviour).
  std::vector<PlannerSetting> sweep;
  for (double x : c.sweepEpsilons(support)) sweep.push_back(PlannerSetting::drcmpc(x, support));
  out.push_back(growsWithEpsilon(c, rows, sweep, "3a"));
  // 3b and 3c: NMPC's and CMPC's medians against the threshold, per scenario.
  {
    const char* c3b = "Monte Carlo: NMPC hovers around the threshold";
    const char* c3c = "Monte Carlo: CMPC slightly above the threshold";
    GroupTally hover, above;
    for (const StudyScenario& s : c.scenarios) {
      const double th = std::sqrt(s.scenario.d_safe);
      const auto nv = distances(rows, s.scenario.name, "", kNmpc);
      const auto cv = distances(rows, s.scenario.name, "", kCmpc);
      if (!nv.empty()) {
        const double mn = median(nv);
        int viol = 0;
        for (const RunRow& r : rows)
          if (monteCarlo(r) && r.scenario == s.scenario.name && r.setting == kNmpc)
            viol += r.violation;
        hover.add(std::abs(mn - th) <= kHoverBand,
                  formatted("%s: median %.3f m vs %.3f m (band +-%.2f), %d of %zu runs violate",
                            s.label.c_str(), mn, th, kHoverBand, viol, nv.size()));
      }
      if (!cv.empty() && !nv.empty()) {
        const double mc = median(cv), mn = median(nv);
        above.add(mc > th && mc > mn && mc - th <= kSlightlyAbove,
                  formatted("%s: CMPC median %.3f m, NMPC %.3f m, threshold %.3f m (slightly: <= "
                            "+%.2f)",
                            s.label.c_str(), mc, mn, th, kSlightlyAbove));
      }
    }
    out.push_back(hover.judge("3b", c3b, "needs Monte Carlo runs of NMPC"));
    out.push_back(above.judge("3c", c3c, "needs Monte Carlo runs of NMPC and CMPC"));
  }
}

void mmdClaim(const StudyConfig& c, const std::vector<MmdRow>& mmd, std::vector<ClaimResult>& out) {
  const char* claim = "MMD: same-behaviour sets far closer than different-behaviour sets";
  GroupTally t;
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
    const double ratio = same > 0.0 ? cross / same : std::numeric_limits<double>::infinity();
    t.add(ratio >= kFarRatio,
          formatted("%s: largest same %.4f, smallest different %.4f, ratio %.1f (far: >= %.0f)",
                    s.label.c_str(), same, cross, ratio, kFarRatio));
  }
  out.push_back(t.judge("4", claim, "needs an MMD table with same- and different-behaviour pairs"));
}

// The Monte Carlo runs of a setting that are not nominal runs (the N_s sweep's included): in a
// scenario, or in all of them when scenario is empty.
std::vector<const RunRow*> timedRuns(const std::vector<RunRow>& rows, const std::string& scenario,
                                     const PlannerSetting& setting) {
  std::vector<const RunRow*> v;
  for (const RunRow& r : rows)
    if (!r.failed && !r.nominal() && r.setting == setting &&
        (scenario.empty() || r.scenario == scenario))
      v.push_back(&r);
  return v;
}

// Their per-step solve times, pooled.
std::vector<double> stepTimes(const std::vector<RunRow>& rows, const std::string& scenario,
                              const PlannerSetting& setting) {
  std::vector<double> v;
  for (const RunRow* r : timedRuns(rows, scenario, setting))
    v.insert(v.end(), r->solve_ms_steps.begin(), r->solve_ms_steps.end());
  return v;
}

// On the samples' support (the DR support the cost claims are about).
void computationClaims(const StudyConfig& c, const std::vector<RunRow>& rows,
                       std::vector<ClaimResult>& out) {
  const char* c5a = "Computation: DRCMPC costs more than NMPC and CMPC";
  const char* c5b = "Computation: DRCMPC's cost grows with epsilon";
  const char* c5c = "Computation: DRCMPC's cost grows roughly linearly in N_s";
  GroupTally costs_more, grows;
  for (const StudyScenario& s : c.scenarios) {
    const auto nv = stepTimes(rows, s.scenario.name, kNmpc);
    const auto cv = stepTimes(rows, s.scenario.name, kCmpc);
    std::vector<double> e, m;
    int deadline = 0, steps = 0;
    for (double x : c.sweepEpsilons(DrSupport::Samples)) {
      const PlannerSetting dr = PlannerSetting::drcmpc(x);
      const auto v = stepTimes(rows, s.scenario.name, dr);
      if (v.empty()) continue;
      e.push_back(x);
      m.push_back(median(v));
      for (const RunRow* r : timedRuns(rows, s.scenario.name, dr)) {
        deadline += r->deadline_steps;
        steps += static_cast<int>(r->solve_ms_steps.size());
      }
    }
    if (e.empty()) continue;
    std::string meds;
    for (size_t k = 0; k < e.size(); ++k)
      meds += formatted("%s%g: %.1f", k ? ", " : "", e[k], m[k]);
    if (!nv.empty() || !cv.empty()) {
      const double base = std::max(nv.empty() ? 0.0 : median(nv), cv.empty() ? 0.0 : median(cv));
      costs_more.add(
          *std::min_element(m.begin(), m.end()) > base,
          formatted("%s: median ms/step NMPC %s, CMPC %s, DRCMPC %s", s.label.c_str(),
                    nv.empty() ? "-" : formatted("%.1f", median(nv)).c_str(),
                    cv.empty() ? "-" : formatted("%.1f", median(cv)).c_str(), meds.c_str()));
    }
    if (e.size() >= 2) {
      const double rho = spearman(e, m);
      grows.add(rho >= kRankCorrelation,
                formatted("%s: rho %.2f over epsilon (%s ms); %d of %d DRCMPC steps hit the "
                          "solver deadline",
                          s.label.c_str(), rho, meds.c_str(), deadline, steps));
    }
  }
  out.push_back(costs_more.judge("5a", c5a, "needs Monte Carlo runs of DRCMPC and NMPC or CMPC"));
  out.push_back(grows.judge("5b", c5b, "needs Monte Carlo runs of DRCMPC at two epsilons"));

  std::vector<double> ns, med;
  for (int n : c.ns_sweep.samples) {
    const auto v = stepTimes(rows, "", PlannerSetting::nsSweep(c.ns_sweep.epsilon, n));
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

// The study's goal for the calibrated radius (docs/robustness.md): no violation in any neutral
// or cooperative cell, fewer than NMPC in every adversarial cell.
void calibratedRadiusClaim(const StudyConfig& c, const std::vector<RunRow>& rows, DrSupport support,
                           std::vector<ClaimResult>& out) {
  const char* claim =
      "Calibrated radius: DRCMPC never violates with neutral or cooperative obstacles, and "
      "less often than NMPC with adversarial ones";
  const char* why = "needs Monte Carlo runs at epsilon \"model\"";
  if (!c.epsilon_model) {
    out.push_back(notEvaluated("6a", claim, why));
    return;
  }
  const PlannerSetting calibrated = PlannerSetting::calibrated(support);
  GroupTally t;
  for (const StudyScenario& s : c.scenarios)
    for (ObstacleBehavior b : c.behaviors) {
      int dr = 0, nm = 0, n_dr = 0, n_nm = 0;
      for (const RunRow& r : rows) {
        if (!monteCarlo(r) || r.scenario != s.scenario.name || r.behavior != toString(b)) continue;
        if (r.setting == calibrated) {
          ++n_dr;
          dr += r.violation;
        } else if (r.setting == kNmpc) {
          ++n_nm;
          nm += r.violation;
        }
      }
      if (n_dr == 0) continue;
      const bool adversarial = b == ObstacleBehavior::Adversarial;
      const bool ok = adversarial ? (n_nm > 0 && dr < nm) : dr == 0;
      t.add(ok, formatted("%s/%s: %d of %d runs violate (NMPC %d of %d)%s", s.label.c_str(),
                          toString(b), dr, n_dr, nm, n_nm, ok ? "" : " x"));
    }
  out.push_back(t.judge("6a", claim, why, t.counted("cells") + t.evidence()));
}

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
// no DRCMPC Monte Carlo run of the settings `of` picks stays behind the obstacle for its whole
// episode. Each run is a group.
template <typename Pick>
ClaimResult getsPast(const StudyConfig& c, const std::vector<RunRow>& rows, Pick of,
                     const std::string& id) {
  const char* claim =
      "Scenario I: no DRCMPC Monte Carlo run stays behind the obstacle for its whole episode";
  const StudyScenario* s = c.scenarioByLabel("I");
  GroupTally t;
  std::map<std::string, int> behind_by;  // setting/behaviour -> runs that stayed behind
  for (const RunRow& r : rows) {
    if (!s || !monteCarlo(r) || r.scenario != s->scenario.name ||
        r.setting.planner != PlannerKind::Drcmpc || !of(r.setting) || r.ego_path.empty())
      continue;
    const bool passes = passesEveryObstacle(r);
    t.add(passes);
    if (!passes) ++behind_by[r.setting.name() + "/" + r.behavior];
  }
  std::string ev = formatted("%d of %d runs stay behind", t.groups() - t.holding(), t.groups());
  for (const auto& [group, n] : behind_by)
    ev += formatted("%s %s: %d", group == behind_by.begin()->first ? ":" : ";", group.c_str(), n);
  return t.judge(id.c_str(), claim, "needs Monte Carlo runs of DRCMPC with their paths", ev);
}

// 6b on one support, any radius, with the study's model and planner configuration.
void getsPastClaim(const StudyConfig& c, const std::vector<RunRow>& rows, DrSupport support,
                   std::vector<ClaimResult>& out) {
  out.push_back(getsPast(
      c, rows,
      [&](const PlannerSetting& p) {
        return p.support == support && p.model.empty() && p.variant.empty();
      },
      "6b"));
}

// Claims 1-3 and 6 on one DR support: NMPC's and CMPC's runs against that support's DRCMPC runs.
void claimsOnOneSupport(const StudyConfig& c, const std::vector<RunRow>& rows, DrSupport support,
                        std::vector<ClaimResult>& out) {
  scenarioOne(c, rows, support, out);
  scenarioTwo(c, rows, support, out);
  monteCarloClaims(c, rows, support, out);
  calibratedRadiusClaim(c, rows, support, out);
  getsPastClaim(c, rows, support, out);
}

// Claim 1c for one DRCMPC setting: its nominal Scenario I run has no violation and a larger
// minimum distance than NMPC's and CMPC's nominal runs.
ClaimResult largestMargin(const StudyConfig& c, const std::vector<RunRow>& rows,
                          const PlannerSetting& setting) {
  const char* claim = "Scenario I: DRCMPC avoids with the largest margin";
  const StudyScenario* s = c.scenarioByLabel("I");
  const RunRow* n = s ? nominalRow(rows, s->scenario.name, kNmpc) : nullptr;
  const RunRow* m = s ? nominalRow(rows, s->scenario.name, kCmpc) : nullptr;
  const RunRow* d = s ? nominalRow(rows, s->scenario.name, setting) : nullptr;
  if (!n || !m || !d)
    return notEvaluated("1c", claim,
                        "needs the nominal runs of NMPC, CMPC and this setting in scenario I");
  const double dd = d->min_distance_any.value_or(NAN);
  return result("1c", claim,
                !d->violation && dd > n->min_distance_any.value_or(NAN) &&
                    dd > m->min_distance_any.value_or(NAN),
                distanceText("DRCMPC", *d) + ", " + distanceText("NMPC", *n) + ", " +
                    distanceText("CMPC", *m));
}

// No violation in any neutral or cooperative Monte Carlo (scenario, behaviour) cell of a setting.
ClaimResult safeWhenNotAdversarial(const StudyConfig& c, const std::vector<RunRow>& rows,
                                   const PlannerSetting& setting) {
  const char* claim = "No violation with neutral or cooperative obstacles";
  GroupTally t;
  for (const StudyScenario& s : c.scenarios)
    for (ObstacleBehavior b : c.behaviors) {
      if (b == ObstacleBehavior::Adversarial) continue;
      int n = 0, viol = 0;
      for (const RunRow& r : rows)
        if (monteCarlo(r) && r.scenario == s.scenario.name && r.behavior == toString(b) &&
            r.setting == setting) {
          ++n;
          viol += r.violation;
        }
      if (n == 0) continue;
      t.add(viol == 0, formatted("%s/%s: %d of %d", s.label.c_str(), toString(b), viol, n));
    }
  return t.judge("V", claim, "needs Monte Carlo runs with neutral or cooperative obstacles",
                 "runs with a violation: " + t.evidence());
}

// Whether a dial line reaches past saturation: its largest epsilon exceeds the median (over its
// Monte Carlo runs) of the saturation radius its responses report.
ClaimResult pastSaturation(const std::vector<RunRow>& rows,
                           const std::vector<PlannerSetting>& sweep) {
  const char* claim = "The dial reaches past saturation";
  std::vector<double> saturation, to_distributions;
  for (const RunRow& r : rows) {
    if (!monteCarlo(r) || std::find(sweep.begin(), sweep.end(), r.setting) == sweep.end()) continue;
    if (r.saturation_radius_median) saturation.push_back(*r.saturation_radius_median);
    if (r.distance_to_distributions_median)
      to_distributions.push_back(*r.distance_to_distributions_median);
  }
  if (saturation.empty() || sweep.empty())
    return notEvaluated("S", claim, "the responses of the line's runs report no saturation_radius");
  const double largest = sweep.back().epsilon.value_or(NAN), m = median(saturation);
  std::string ev = formatted(
      "largest epsilon %g; saturation radius reported: median %.3f over %zu runs (run medians "
      "%.3f to %.3f)",
      largest, m, saturation.size(), *std::min_element(saturation.begin(), saturation.end()),
      *std::max_element(saturation.begin(), saturation.end()));
  if (!to_distributions.empty())
    ev += formatted("; distance to the distributions: median %.3f", median(to_distributions));
  return result("S", claim, largest > m, ev);
}

}  // namespace

int commonRuns(const StudyConfig& c, const std::vector<PlannerSetting>& sweep) {
  int runs = c.runs;
  for (const PlannerSetting& p : sweep) runs = std::min(runs, c.runsOf(p));
  return runs;
}

std::string DialLine::title() const {
  std::string t = toString(support);
  t += model.empty() ? ", study model" : ", model " + model;
  if (!variant.empty()) t += ", " + variant;
  return t;
}

PlannerSetting DialLine::at(double epsilon) const {
  return PlannerSetting::dial(epsilon, support, model, variant);
}

std::vector<DialLine> dialLines(const StudyConfig& c) {
  std::vector<DialLine> out;
  if (!c.dial.enabled()) return out;
  for (const PlannerSetting& p : c.dialSettings()) {
    const DialLine l{p.model, p.variant, p.support};
    bool seen = false;
    for (const DialLine& o : out)
      seen = seen || (o.model == l.model && o.variant == l.variant && o.support == l.support);
    if (!seen) out.push_back(l);
  }
  return out;
}

std::vector<ClaimResult> evaluateDialClaims(const StudyConfig& c, const std::vector<RunRow>& rows) {
  std::vector<ClaimResult> out;
  for (const DialLine& line : dialLines(c)) {
    std::vector<PlannerSetting> sweep;
    for (double e : c.dial.epsilons) sweep.push_back(line.at(e));
    for (ClaimResult r : {growsWithEpsilon(c, rows, sweep, "3a"), pastSaturation(rows, sweep)}) {
      r.line = line.title();
      out.push_back(std::move(r));
    }
    for (const PlannerSetting& p : sweep) {
      std::vector<ClaimResult> at = {
          largestMargin(c, rows, p),
          getsPast(
              c, rows, [&](const PlannerSetting& q) { return q == p; }, "6b"),
          safeWhenNotAdversarial(c, rows, p)};
      for (ClaimResult& r : at) {
        r.line = line.title();
        r.epsilon = p.epsilon;
        out.push_back(std::move(r));
      }
    }
  }
  return out;
}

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

std::vector<ClaimResult> evaluateClaims(const StudyConfig& c, const std::vector<RunRow>& rows,
                                        const std::vector<MmdRow>& mmd) {
  std::vector<ClaimResult> out;
  if (c.supports.size() == 1 && c.supports[0] == DrSupport::Samples) {
    claimsOnOneSupport(c, rows, DrSupport::Samples, out);
  } else {
    // Claims 1-3 and 6 once per support, their ids marked with it ("3a [reachable]").
    for (DrSupport support : c.supports) {
      const size_t first = out.size();
      claimsOnOneSupport(c, rows, support, out);
      for (size_t k = first; k < out.size(); ++k)
        out[k].id += std::string(" [") + toString(support) + "]";
    }
  }
  mmdClaim(c, mmd, out);
  computationClaims(c, rows, out);
  return out;
}

}  // namespace drcmpc
