#include "study/report/report.h"

#include <cmath>
#include <map>

#include "core/sim/episode.h"
#include "io/atomic_file.h"
#include "io/episode_log.h"
#include "io/json_read.h"
#include "study/claims.h"
#include "study/mmd_table.h"
#include "study/report/box_plot.h"
#include "study/report/line_chart.h"
#include "study/report/svg.h"
#include "study/report/trajectory_figure.h"
#include "study/run_plan.h"
#include "study/stats.h"
#include "study/study_manifest.h"
#include "study/study_outputs.h"
#include "study/text_format.h"

namespace drcmpc {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string html(const std::string& s) { return svg::escape(s); }

// Markdown table cells: a '|' would end the cell.
std::string md(const std::string& s) {
  std::string out;
  for (char c : s) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

// "NMPC", "CMPC", "DRCMPC eps=0.1", "DRCMPC reachable eps=model", "DRCMPC eps=0.1 N_s=16".
std::string plannerTitle(const PlannerSetting& p) {
  switch (p.planner) {
    case PlannerKind::Nmpc:
      return "NMPC";
    case PlannerKind::Cmpc:
      return "CMPC";
    case PlannerKind::Drcmpc:
      break;
  }
  std::string t = "DRCMPC";
  if (p.support == DrSupport::Reachable) t += " reachable";
  if (p.epsilon_from_model)
    t += " eps=model";
  else if (p.epsilon)
    t += formatted(" eps=%g", *p.epsilon);
  if (p.ns) t += formatted(" N_s=%d", *p.ns);
  if (!p.model.empty()) t += " model " + p.model;
  if (!p.variant.empty()) t += " " + p.variant;
  return t;
}

struct Figure {
  std::string id;  // file stem and HTML id
  std::string title;
  std::string caption;
  std::string svg_inline, svg_file;
};

struct Table {
  std::string id;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

std::string htmlTable(const Table& t) {
  std::string s = "<table id=\"" + t.id + "\">\n<thead><tr>";
  for (const std::string& h : t.header) s += "<th>" + html(h) + "</th>";
  s += "</tr></thead>\n<tbody>\n";
  for (const auto& r : t.rows) {
    s += "<tr>";
    for (const std::string& c : r) {
      std::string cls;
      if (c == "holds") cls = " class=\"holds\"";
      if (c == "does not hold") cls = " class=\"fails\"";
      if (c == "not evaluated") cls = " class=\"na\"";
      s += "<td" + cls + ">" + html(c) + "</td>";
    }
    s += "</tr>\n";
  }
  return s + "</tbody></table>\n";
}

std::string mdTable(const Table& t) {
  std::string s = "|";
  // Appended piece by piece: GCC 12's -Wrestrict misfires on "x" + std::string (bug 105329).
  for (const std::string& h : t.header) {
    s += ' ';
    s += md(h);
    s += " |";
  }
  s += "\n|";
  for (size_t k = 0; k < t.header.size(); ++k) s += " --- |";
  s += "\n";
  for (const auto& r : t.rows) {
    s += "|";
    for (const std::string& c : r) {
      s += ' ';
      s += md(c);
      s += " |";
    }
    s += "\n";
  }
  return s;
}

// A Monte Carlo run (neither the nominal run nor one of the N_s sweep) of one cell of the
// study: scenario, obstacle behaviour, planner setting. Failed runs are in a cell too.
bool inCell(const RunRow& r, const std::string& scenario, const std::string& behavior,
            const PlannerSetting& setting) {
  return !r.nominal() && !r.nsSweep() && r.scenario == scenario && r.behavior == behavior &&
         r.setting == setting;
}

// The run a scenario figure shows for a setting: the nominal run, else run 0 of the figure
// behaviour.
const RunRow* figureRow(const std::vector<RunRow>& rows, const StudyScenario& s,
                        const PlannerSetting& setting) {
  const RunRow* fallback = nullptr;
  for (const RunRow& r : rows) {
    if (r.failed || r.scenario != s.scenario.name || r.setting != setting) continue;
    if (r.nominal()) return &r;
    if (r.run == 0 && r.behavior == toString(s.figure_behavior)) fallback = &r;
  }
  return fallback;
}

// Every setting but the N_s sweep's (the per-group table's rows); with `plain`, only those with
// the study's model and planner configuration (the box plots' and trajectories' series: the main
// sweep and the dial's cells of the study's own model).
std::vector<PlannerSetting> settingsOf(const StudyConfig& c, bool plain) {
  std::vector<PlannerSetting> out;
  for (const PlannerSetting& p : c.settings())
    if (!p.ns && (!plain || (p.model.empty() && p.variant.empty()))) out.push_back(p);
  return out;
}

// What a study directory holds, read once for every figure and table.
struct Study {
  fs::path dir;
  json manifest;
  StudyConfig config;
  std::vector<RunSpec> all;
  std::vector<RunRow> rows;
  std::vector<MmdRow> mmd;
  std::vector<ClaimResult> claims, dial_claims;
  std::optional<json> timing;
  std::vector<PlannerSetting> settings;        // the main sweep's (box plots, trajectories)
  std::vector<std::string> series;             // their titles, in order
  std::vector<PlannerSetting> table_settings;  // and the dial's (the per-group table)
};

Study readStudy(const fs::path& dir) {
  Study st;
  st.dir = dir;
  std::optional<json> manifest;
  try {
    manifest = readManifest(dir);
  } catch (const FieldError& e) {
    throw FieldError("DIR", e.what());
  }
  if (!manifest) throw FieldError("DIR", "'" + dir.string() + "' holds no study.json");
  st.manifest = *manifest;
  st.config = configFromManifest(st.manifest);
  st.all = enumerateRuns(st.config);
  st.rows = readRows(dir, st.all);
  st.mmd = mmdTable(st.config, st.rows);
  st.claims = evaluateClaims(st.config, st.rows, st.mmd);
  try {
    if (fs::exists(dir / "timing.json"))
      st.timing = json_read::parseFile((dir / "timing.json").string());
  } catch (const std::exception&) {
  }
  st.dial_claims = evaluateDialClaims(st.config, st.rows);
  st.settings = settingsOf(st.config, true);
  for (const PlannerSetting& p : st.settings) st.series.push_back(plannerTitle(p));
  st.table_settings = settingsOf(st.config, false);
  return st;
}

// One trajectory figure per scenario: the nominal run (or run 0) of each planner.
void addTrajectoryFigures(const Study& st, std::vector<Figure>& figures) {
  const std::optional<double> fe = st.config.figureEpsilon();
  for (const StudyScenario& s : st.config.scenarios) {
    std::vector<TrajectoryPanel> panels;
    std::string shown;
    for (const PlannerSetting& p : st.settings) {
      if (p.planner == PlannerKind::Drcmpc && p.epsilon != fe) continue;
      const RunRow* r = figureRow(st.rows, s, p);
      if (!r) continue;
      try {
        const JsonLines log = readJsonLinesFile(runLogPath(st.dir, r->key).string());
        std::string title = plannerTitle(p) + formatted(": min distance %.3f m%s",
                                                        r->min_distance_any.value_or(NAN),
                                                        r->violation ? " (VIOLATION)" : "");
        title += r->lane_change_t ? formatted(", lane change starts at %.2f s", *r->lane_change_t)
                                  : std::string(", stays in its lane");
        panels.push_back(trajectoryPanel(log.records, title));
        shown = r->nominal() ? "nominal run" : "run 0";
        shown += " (" + r->behavior + " obstacles)";
      } catch (const std::exception&) {
        // A log that does not read leaves its panel out; the tables still show the run.
      }
    }
    if (panels.empty()) continue;
    const std::string title = "Scenario " + s.label + " (" + s.scenario.name + "): " + shown;
    figures.push_back(
        {"traj-" + s.scenario.name, title,
         "Actual paths of the ego (red) and obstacles (blue), dots every second; dashed: the "
         "ego's plan at the marked steps k, crosses: the obstacles' positions the planner "
         "predicted then (constant velocity for NMPC, the CKME mean for CMPC and DRCMPC). The "
         "dashed ellipse is sqrt(d_safe) around the obstacle at the closest approach.",
         trajectoryFigureSvg(title, panels, false), trajectoryFigureSvg(title, panels, true)});
  }
}

// Minimum distance box plots, per scenario and obstacle.
void addMinDistanceFigures(const Study& st, std::vector<Figure>& figures) {
  for (const StudyScenario& s : st.config.scenarios)
    for (size_t o = 0; o < s.scenario.obstacles.size(); ++o) {
      BoxPlotSpec spec;
      spec.title = "Scenario " + s.label + ": minimum distance to " + s.scenario.obstacles[o].id;
      spec.y_label = "min distance [m]";
      spec.series = st.series;
      spec.threshold = std::sqrt(s.scenario.d_safe);
      spec.threshold_label = formatted("sqrt(d_safe) = %.3f m", *spec.threshold);
      for (ObstacleBehavior b : st.config.behaviors) {
        BoxGroup g;
        g.label = toString(b);
        for (const PlannerSetting& p : st.settings) {
          std::vector<double> v;
          for (const RunRow& r : st.rows)
            if (!r.failed && inCell(r, s.scenario.name, g.label, p) && o < r.min_distance.size())
              v.push_back(r.min_distance[o]);
          g.values.push_back(v);
        }
        spec.groups.push_back(g);
      }
      figures.push_back(
          {"mindist-" + s.scenario.name + "-" + s.scenario.obstacles[o].id, spec.title,
           "Per Monte Carlo run, the minimum over the episode of the distance between the ego "
           "and this obstacle (paper fig:ambiguity_radius" +
               std::string(s.scenario.obstacles.size() > 1 ? "_multi" : "") +
               "). Boxes: quartiles; whiskers: 1.5 IQR; dots: beyond. Red: the safety threshold.",
           boxPlotSvg(spec, false), boxPlotSvg(spec, true)});
    }
}

// Solve time box plots, per scenario.
void addSolveTimeFigures(const Study& st, std::vector<Figure>& figures) {
  const StudyConfig& c = st.config;
  for (const StudyScenario& s : c.scenarios) {
    BoxPlotSpec spec;
    spec.title = "Scenario " + s.label + ": solve time per step";
    spec.y_label = "solve time per step [ms] (log)";
    spec.series = st.series;
    spec.log_y = true;
    if (c.hasDeadline()) {
      spec.threshold = *c.solver_deadline_s * 1000.0;
      spec.threshold_label = formatted("solver deadline %.0f ms", *spec.threshold);
    }
    for (ObstacleBehavior b : c.behaviors) {
      BoxGroup g;
      g.label = toString(b);
      for (const PlannerSetting& p : st.settings) {
        std::vector<double> v;
        for (const RunRow& r : st.rows)
          if (!r.failed && inCell(r, s.scenario.name, g.label, p))
            v.insert(v.end(), r.solve_ms_steps.begin(), r.solve_ms_steps.end());
        g.values.push_back(v);
      }
      spec.groups.push_back(g);
    }
    figures.push_back(
        {"solvetime-" + s.scenario.name, spec.title,
         std::string("Wall time of every plan() call of the Monte Carlo runs (paper fig:time), "
                     "pooled over steps and runs.") +
             (c.hasDeadline() ? " A solve that hits the deadline is retried softened, so a step "
                                "can take up to twice the deadline before the braking fallback."
                              : " No deadline: each solve ends at convergence or Ipopt's "
                                "iteration limit."),
         boxPlotSvg(spec, false), boxPlotSvg(spec, true)});
  }
}

// Solve time against N_s; without an N_s sweep, the note that says where it is measured instead.
std::string addNsSweepFigure(const Study& st, std::vector<Figure>& figures) {
  const StudyConfig& c = st.config;
  LineChartSpec spec;
  spec.title = "DRCMPC solve time per step against N_s";
  spec.x_label = "N_s (training samples per step)";
  spec.y_label = "solve time per step [ms]";
  LineSeries med{"median", {}, {}}, p90{"p90", {}, {}};
  for (int n : c.ns_sweep.samples) {
    const PlannerSetting p = PlannerSetting::nsSweep(c.ns_sweep.epsilon, n);
    std::vector<double> v;
    for (const RunRow& r : st.rows)
      if (!r.failed && r.setting == p)
        v.insert(v.end(), r.solve_ms_steps.begin(), r.solve_ms_steps.end());
    if (v.empty()) continue;
    med.points.push_back({static_cast<double>(n), median(v)});
    p90.points.push_back({static_cast<double>(n), quantile(v, 0.9)});
  }
  if (med.points.empty())
    return "This study has no N_s sweep (ns_sweep in the study configuration), so solve time "
           "against N_s is not plotted here: it is measured by bench/plan_bench, with the "
           "results in docs/benchmarks.md of the repository.";
  spec.series = {med, p90};
  figures.push_back(
      {"solvetime-ns", spec.title,
       formatted("The N_s sweep: DRCMPC at eps = %g on scenario %s with %s obstacles, %d runs per "
                 "N_s, fixture models (trainer/fixture_model.h) of each N_s.",
                 c.ns_sweep.epsilon, c.ns_sweep.scenario.c_str(), toString(c.ns_sweep.behavior),
                 c.ns_sweep.runs),
       lineChartSvg(spec, false), lineChartSvg(spec, true)});
  return "";
}

// The share of a run's steps that ended in the braking fallback.
double fallbackShare(const RunRow& r) {
  const auto it = r.statuses.find("fallback");
  return r.steps > 0 && it != r.statuses.end() ? static_cast<double>(it->second) / r.steps : 0.0;
}

// The dial (StudyConfig::dial): per scenario and behaviour, the median over the Monte Carlo runs
// of the smallest distance and of the fallback share against epsilon, a line per dial line
// (support, model, planner configuration), bars from the 25th to the 75th percentile.
void addDialFigures(const Study& st, std::vector<Figure>& figures) {
  const StudyConfig& c = st.config;
  const std::vector<DialLine> lines = dialLines(c);
  if (lines.empty()) return;
  struct Measure {
    const char* id;
    const char* title;
    const char* y_label;
    double (*of)(const RunRow&);
  };
  const Measure measures[] = {{"distance", "smallest distance", "median smallest distance [m]",
                               [](const RunRow& r) { return r.min_distance_any.value_or(NAN); }},
                              {"fallback", "fallback share",
                               "median share of steps in the braking fallback", fallbackShare}};
  for (const StudyScenario& s : c.scenarios)
    for (ObstacleBehavior b : c.behaviors)
      for (const Measure& m : measures) {
        LineChartSpec spec;
        spec.title =
            formatted("Dial: %s, scenario %s, %s obstacles", m.title, s.label.c_str(), toString(b));
        spec.x_label = "epsilon (the MMD ball's radius)";
        spec.y_label = m.y_label;
        spec.caption_x = "points: median over the runs; bars: 25th to 75th percentile";
        for (const DialLine& line : lines) {
          LineSeries series{line.title(), {}, {}};
          std::vector<PlannerSetting> sweep;
          for (double e : c.dial.epsilons) sweep.push_back(line.at(e));
          const int runs = commonRuns(c, sweep);  // the same initial states at every epsilon
          for (const PlannerSetting& p : sweep) {
            const double e = *p.epsilon;
            std::vector<double> v;
            for (const RunRow& r : st.rows)
              if (!r.failed && r.run < runs && inCell(r, s.scenario.name, toString(b), p)) {
                const double x = m.of(r);
                if (std::isfinite(x)) v.push_back(x);
              }
            if (v.empty()) continue;
            series.points.push_back({e, median(v)});
            series.spread.push_back({quantile(v, 0.25), quantile(v, 0.75)});
          }
          if (!series.points.empty()) spec.series.push_back(series);
        }
        if (spec.series.empty()) continue;
        figures.push_back(
            {std::string("dial-") + m.id + "-" + s.scenario.name + "-" + toString(b), spec.title,
             formatted("The robustness dial: DRCMPC's Monte Carlo runs at each epsilon of the "
                       "dial (%s), one line per support, model and planner configuration, each "
                       "epsilon over the same runs (the line's first runs where the main sweep "
                       "runs more).",
                       [&] {
                         std::string e;
                         for (double x : c.dial.epsilons)
                           e += (e.empty() ? "" : ", ") + formatted("%g", x);
                         return e;
                       }()
                           .c_str()),
             lineChartSvg(spec, false), lineChartSvg(spec, true)});
      }
}

Table dialClaimTable(const Study& st) {
  Table t{"dial-claims",
          {"dial line", "epsilon", "claim", "statement", "evidence (measured)", "verdict"},
          {}};
  for (const ClaimResult& r : st.dial_claims)
    t.rows.push_back({r.line, r.epsilon ? formatted("%g", *r.epsilon) : std::string("all"), r.id,
                      r.claim, r.evidence, toString(r.verdict)});
  return t;
}

Table claimTable(const Study& st) {
  Table t{"claims", {"claim", "statement", "evidence (measured)", "verdict"}, {}};
  for (const ClaimResult& r : st.claims)
    t.rows.push_back({r.id, r.claim, r.evidence, toString(r.verdict)});
  return t;
}

Table mmdTableOf(const Study& st) {
  Table t{"mmd",
          {"scenario", "behaviours", "n_a", "n_b", "bandwidth l", "MMD (biased)", "MMD^2 (biased)",
           "MMD^2 (unbiased)"},
          {}};
  for (const MmdRow& m : st.mmd)
    t.rows.push_back(
        {m.scenario_label, m.behavior_a + " vs " + m.behavior_b, std::to_string(m.estimate.n),
         std::to_string(m.estimate.m), formatted("%.4g", m.estimate.length_scale),
         formatted("%.5f", m.estimate.mmd_biased), formatted("%.6f", m.estimate.mmd2_biased),
         m.estimate.mmd2_unbiased ? formatted("%.6f", *m.estimate.mmd2_unbiased) : "-"});
  return t;
}

// One row per (scenario, behaviour, planner) cell that has runs.
Table groupTable(const Study& st) {
  Table t{"groups",
          {"scenario", "behaviour", "planner", "runs", "failed", "violations",
           "median min distance [m]", "median ms/step", "p90 ms/step", "deadline steps",
           "fallback steps"},
          {}};
  for (const StudyScenario& s : st.config.scenarios)
    for (ObstacleBehavior b : st.config.behaviors)
      for (const PlannerSetting& p : st.table_settings) {
        int n = 0, failed = 0, viol = 0, deadline = 0, fallback = 0;
        std::vector<double> d, ms;
        for (const RunRow& r : st.rows) {
          if (!inCell(r, s.scenario.name, toString(b), p)) continue;
          ++n;
          if (r.failed) {
            ++failed;
            continue;
          }
          viol += r.violation;
          deadline += r.deadline_steps;
          if (auto it = r.statuses.find("fallback"); it != r.statuses.end()) fallback += it->second;
          if (r.min_distance_any) d.push_back(*r.min_distance_any);
          ms.insert(ms.end(), r.solve_ms_steps.begin(), r.solve_ms_steps.end());
        }
        if (n == 0) continue;
        t.rows.push_back({s.label, toString(b), plannerTitle(p), std::to_string(n),
                          std::to_string(failed), std::to_string(viol),
                          d.empty() ? "-" : formatted("%.3f", median(d)),
                          ms.empty() ? "-" : formatted("%.1f", median(ms)),
                          ms.empty() ? "-" : formatted("%.1f", quantile(ms, 0.9)),
                          std::to_string(deadline), std::to_string(fallback)});
      }
  return t;
}

// The sentences about the study itself: what ran, with which model and deadline, how long.
struct StudyFacts {
  std::string runs, model, deadline, wall, mmd_note;
};

StudyFacts studyFacts(const Study& st) {
  const StudyConfig& c = st.config;
  StudyFacts f;
  int failed = 0;
  for (const RunRow& r : st.rows) failed += r.failed;
  f.runs = formatted("%d of %d runs present", static_cast<int>(st.rows.size()),
                     static_cast<int>(st.all.size()));
  f.runs += formatted(" (%d failed); %d runs per cell, %d steps per episode, seed %llu", failed,
                      c.runs, c.steps, static_cast<unsigned long long>(c.seed));
  f.model = "none";
  if (st.manifest.contains("model") && st.manifest["model"].is_object()) {
    const json& m = st.manifest["model"];
    f.model = formatted("%s v%d (N_s = %d, digest %s)", m.value("name", "?").c_str(),
                        m.value("version", 0), m.value("n_s", 0), m.value("digest", "?").c_str());
  }
  if (st.timing) {
    const json& t = *st.timing;
    f.wall = formatted("Last invocation: %.1f s wall, %d jobs, shard %s, %d runs run, %d kept.",
                       t.value("wall_s", 0.0), t.value("jobs", 0), t.value("shard", "?").c_str(),
                       t.value("ran", 0), t.value("kept", 0));
    const size_t n = t.contains("history") ? t["history"].size() : 1;
    if (n > 1)
      f.wall +=
          formatted(" All %zu recorded invocations: %.1f s wall (killed ones are not recorded).", n,
                    t.value("total_wall_s", 0.0));
  }
  f.deadline = c.hasDeadline() ? formatted("%.3g s (wall-clock)", *c.solver_deadline_s)
                               : std::string("none (offline: outcomes depend on the seed alone)");
  std::string planners;
  for (const std::string& p : c.mmd_planners) planners += (planners.empty() ? "" : ", ") + p;
  f.mmd_note =
      "Featurisation: each run's obstacle trajectories (px - px(0), py) over the whole episode, "
      "flattened (all obstacles). Sets: Monte Carlo runs of " +
      planners +
      "; 'a vs b' compares the even-indexed runs of a with the odd-indexed runs of b (so a vs a "
      "is two independent sets). RBF kernel, bandwidth l by the median heuristic over the "
      "scenario's pooled vectors. MMD (biased) = sqrt of the biased V-statistic MMD^2; the "
      "unbiased U-statistic MMD^2 can be negative.";
  return f;
}

const char* const kDialClaimsNote =
    "Per line of the dial (support, model, planner configuration): 3a over the dial's epsilons "
    "(every (scenario, behaviour) group: Spearman of epsilon and the median smallest distance >= "
    "0.8, the last median above the first); S (the largest epsilon is past the median saturation "
    "radius the planner reported in the line's runs); per epsilon: 1c (the nominal Scenario I run "
    "keeps a "
    "larger distance than NMPC's and CMPC's, without a violation), 6b (no Monte Carlo run in "
    "Scenario I stays behind the obstacle all episode), V (no violation in any neutral or "
    "cooperative cell). Criteria: docs/study.md, study/claims.h.";

// Everything the two documents show, in the order they show it.
struct ReportContent {
  std::string name, description;
  StudyFacts facts;
  Table claims, dial_claims, mmd, groups;
  std::vector<Figure> figures;
  std::string ns_note;  // empty when the N_s figure is there
};

std::string indexHtml(const ReportContent& r) {
  std::string h =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>drcmpc study " +
      html(r.name) +
      "</title>\n<style>\nbody{font-family:Helvetica,Arial,sans-serif;max-width:1100px;margin:2em "
      "auto;padding:0 1em;color:#222}\ntable{border-collapse:collapse;margin:1em "
      "0;font-size:13px}\nth,td{border:1px solid #ccc;padding:4px 8px;text-align:left;vertical-"
      "align:top}\nth{background:#f0f0f0}\ntd.holds{background:#dff0d8}\ntd.fails{background:#"
      "f2dede}\ntd.na{background:#f5f5f5;color:#777}\nfigure{margin:1.5em 0}\nfigcaption{font-"
      "size:13px;color:#444;max-width:900px}\nsvg{max-width:100%;height:auto}\n</style></"
      "head><body>\n";
  h += "<h1>Study " + html(r.name) + "</h1>\n<p>" + html(r.description) + "</p>\n";
  h += "<p>" + html(r.facts.runs) + ". Model: " + html(r.facts.model) + ". Solver deadline " +
       html(r.facts.deadline) + ". " + html(r.facts.wall) + "</p>\n";
  h += "<h2>Claims of the paper</h2>\n<p>Each verdict is computed from this study's data "
       "(claims: docs/problem.md section 8; criteria: docs/study.md, study/claims.h).</p>\n" +
       htmlTable(r.claims);
  if (!r.dial_claims.rows.empty())
    h += "<h2>The dial: claims per setting</h2>\n<p>" + html(kDialClaimsNote) + "</p>\n" +
         htmlTable(r.dial_claims);
  h += "<h2>MMD between obstacle behaviours (tab:divergence)</h2>\n" + htmlTable(r.mmd) + "<p>" +
       html(r.facts.mmd_note) + "</p>\n";
  h += "<h2>Figures</h2>\n";
  for (const Figure& f : r.figures)
    h += "<figure id=\"" + f.id + "\">\n" + f.svg_inline + "<figcaption>" + html(f.caption) +
         "</figcaption>\n</figure>\n";
  if (!r.ns_note.empty()) h += "<p id=\"solvetime-ns-note\">" + html(r.ns_note) + "</p>\n";
  h += "<h2>Per group</h2>\n" + htmlTable(r.groups) + "</body></html>\n";
  return h;
}

// The figures are the SVG files beside report.md.
std::string reportMarkdown(const ReportContent& r) {
  std::string m = "# Study " + r.name + "\n\n" + r.description + "\n\n" + r.facts.runs +
                  ". Model: " + r.facts.model + ". Solver deadline " + r.facts.deadline + ". " +
                  r.facts.wall + "\n\n";
  m += "## Claims of the paper\n\nEach verdict is computed from this study's data (claims: "
       "docs/problem.md section 8; criteria: docs/study.md, study/claims.h).\n\n" +
       mdTable(r.claims);
  if (!r.dial_claims.rows.empty())
    m += std::string("\n## The dial: claims per setting\n\n") + kDialClaimsNote + "\n\n" +
         mdTable(r.dial_claims);
  m += "\n## MMD between obstacle behaviours (tab:divergence)\n\n" + mdTable(r.mmd) + "\n" +
       r.facts.mmd_note + "\n\n## Figures\n\n";
  for (const Figure& f : r.figures) {
    const std::string file = f.id + ".svg";
    m += "### " + f.title + "\n\n![" + f.title + "](" + file + ")\n\n" + f.caption + "\n\n";
  }
  if (!r.ns_note.empty()) m += r.ns_note + "\n\n";
  m += "## Per group\n\n" + mdTable(r.groups);
  return m;
}

}  // namespace

ReportResult writeReport(const fs::path& dir) {
  const Study st = readStudy(dir);
  ReportContent content{st.config.name,
                        st.config.description,
                        studyFacts(st),
                        claimTable(st),
                        dialClaimTable(st),
                        mmdTableOf(st),
                        groupTable(st),
                        {},
                        ""};
  addTrajectoryFigures(st, content.figures);
  addMinDistanceFigures(st, content.figures);
  addSolveTimeFigures(st, content.figures);
  addDialFigures(st, content.figures);
  content.ns_note = addNsSweepFigure(st, content.figures);

  const fs::path out = dir / "report";
  fs::create_directories(out);
  ReportResult result;
  for (const Figure& f : content.figures) {
    const std::string file = f.id + ".svg";
    writeFileAtomically((out / file).string(), f.svg_file);
    result.figures.push_back(file);
  }
  result.index_html = out / "index.html";
  result.markdown = out / "report.md";
  writeFileAtomically(result.index_html.string(), indexHtml(content));
  writeFileAtomically(result.markdown.string(), reportMarkdown(content));
  result.rows = static_cast<int>(st.rows.size());
  result.study_runs = static_cast<int>(st.all.size());
  result.claims = st.claims;
  result.dial_claims = st.dial_claims;
  return result;
}

}  // namespace drcmpc
