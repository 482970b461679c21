#include "study/report/report.h"

#include <cmath>
#include <cstdarg>
#include <cstdio>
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

namespace drcmpc {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string fmt(const char* f, ...) {
  char buf[1024];
  va_list ap;
  va_start(ap, f);
  std::vsnprintf(buf, sizeof buf, f, ap);
  va_end(ap);
  return buf;
}

std::string html(const std::string& s) { return svg::escape(s); }

// Markdown table cells: a '|' would end the cell.
std::string md(const std::string& s) {
  std::string out;
  for (char c : s) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

std::string plannerTitle(const std::string& setting) {
  if (setting == "nmpc") return "NMPC";
  if (setting == "cmpc") return "CMPC";
  if (setting == "drcmpc-emodel") return "DRCMPC eps=model";
  if (setting == "drcmpc-reach-emodel") return "DRCMPC reachable eps=model";
  if (setting.rfind("drcmpc-e", 0) == 0) return "DRCMPC eps=" + setting.substr(8);
  if (setting.rfind("drcmpc-reach-e", 0) == 0) return "DRCMPC reachable eps=" + setting.substr(14);
  return setting;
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

// The run a scenario figure shows for a setting: the nominal run, else run 0 of the figure
// behaviour.
const RunRow* figureRow(const std::vector<RunRow>& rows, const StudyScenario& s,
                        const std::string& setting) {
  const RunRow* fallback = nullptr;
  for (const RunRow& r : rows) {
    if (r.failed || r.scenario != s.scenario.name || r.setting != setting) continue;
    if (r.nominal()) return &r;
    if (r.run == 0 && r.behavior == toString(s.figure_behavior)) fallback = &r;
  }
  return fallback;
}

std::vector<PlannerSetting> mainSettings(const StudyConfig& c) {
  std::vector<PlannerSetting> out;
  for (const PlannerSetting& p : c.settings())
    if (!p.ns) out.push_back(p);
  return out;
}

}  // namespace

ReportResult writeReport(const fs::path& dir) {
  std::optional<json> manifest;
  try {
    manifest = readManifest(dir);
  } catch (const FieldError& e) {
    throw FieldError("DIR", e.what());
  }
  if (!manifest) throw FieldError("DIR", "'" + dir.string() + "' holds no study.json");
  const StudyConfig c = configFromManifest(*manifest);
  const std::vector<RunSpec> all = enumerateRuns(c);
  const std::vector<RunRow> rows = readRows(dir, all);
  const std::vector<MmdRow> mmd = mmdTable(c, rows);
  const std::vector<ClaimResult> claims = evaluateClaims(c, rows, mmd);
  std::optional<json> timing;
  try {
    if (fs::exists(dir / "timing.json"))
      timing = json_read::parseFile((dir / "timing.json").string());
  } catch (const std::exception&) {
  }

  const fs::path out = dir / "report";
  fs::create_directories(out);
  std::vector<Figure> figures;
  auto add = [&](std::string id, std::string title, std::string caption, std::string inline_svg,
                 std::string file_svg) {
    figures.push_back({std::move(id), std::move(title), std::move(caption), std::move(inline_svg),
                       std::move(file_svg)});
  };
  const std::vector<PlannerSetting> settings = mainSettings(c);
  const std::optional<double> fe = c.figureEpsilon();

  // Scenario figures.
  for (const StudyScenario& s : c.scenarios) {
    std::vector<TrajectoryPanel> panels;
    std::string shown;
    for (const PlannerSetting& p : settings) {
      if (p.planner == PlannerKind::Drcmpc && p.epsilon != fe) continue;
      const RunRow* r = figureRow(rows, s, p.name());
      if (!r) continue;
      try {
        const JsonLines log = readJsonLinesFile(runLogPath(dir, r->key).string());
        std::string title = plannerTitle(p.name()) + fmt(": min distance %.3f m%s",
                                                         r->min_distance_any.value_or(NAN),
                                                         r->violation ? " (VIOLATION)" : "");
        title += r->lane_change_t ? fmt(", lane change starts at %.2f s", *r->lane_change_t)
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
    add("traj-" + s.scenario.name, title,
        "Actual paths of the ego (red) and obstacles (blue), dots every second; dashed: the "
        "ego's plan at the marked steps k, crosses: the obstacles' positions the planner "
        "predicted then (constant velocity for NMPC, the CKME mean for CMPC and DRCMPC). The "
        "dashed ellipse is sqrt(d_safe) around the obstacle at the closest approach.",
        trajectoryFigureSvg(title, panels, false), trajectoryFigureSvg(title, panels, true));
  }

  std::vector<std::string> series;
  for (const PlannerSetting& p : settings) series.push_back(plannerTitle(p.name()));
  // Minimum distance box plots, per scenario and obstacle.
  for (const StudyScenario& s : c.scenarios)
    for (size_t o = 0; o < s.scenario.obstacles.size(); ++o) {
      BoxPlotSpec spec;
      spec.title = "Scenario " + s.label + ": minimum distance to " + s.scenario.obstacles[o].id;
      spec.y_label = "min distance [m]";
      spec.series = series;
      spec.threshold = std::sqrt(s.scenario.d_safe);
      spec.threshold_label = fmt("sqrt(d_safe) = %.3f m", *spec.threshold);
      for (ObstacleBehavior b : c.behaviors) {
        BoxGroup g;
        g.label = toString(b);
        for (const PlannerSetting& p : settings) {
          std::vector<double> v;
          for (const RunRow& r : rows)
            if (!r.failed && !r.nominal() && !r.ns_sweep && r.scenario == s.scenario.name &&
                r.behavior == g.label && r.setting == p.name() && o < r.min_distance.size())
              v.push_back(r.min_distance[o]);
          g.values.push_back(v);
        }
        spec.groups.push_back(g);
      }
      add("mindist-" + s.scenario.name + "-" + s.scenario.obstacles[o].id, spec.title,
          "Per Monte Carlo run, the minimum over the episode of the distance between the ego and "
          "this obstacle (paper fig:ambiguity_radius" +
              std::string(s.scenario.obstacles.size() > 1 ? "_multi" : "") +
              "). Boxes: quartiles; whiskers: 1.5 IQR; dots: beyond. Red: the safety threshold.",
          boxPlotSvg(spec, false), boxPlotSvg(spec, true));
    }
  // Solve time box plots, per scenario.
  for (const StudyScenario& s : c.scenarios) {
    BoxPlotSpec spec;
    spec.title = "Scenario " + s.label + ": solve time per step";
    spec.y_label = "solve time per step [ms] (log)";
    spec.series = series;
    spec.log_y = true;
    if (c.hasDeadline()) {
      spec.threshold = *c.solver_deadline_s * 1000.0;
      spec.threshold_label = fmt("solver deadline %.0f ms", *spec.threshold);
    }
    for (ObstacleBehavior b : c.behaviors) {
      BoxGroup g;
      g.label = toString(b);
      for (const PlannerSetting& p : settings) {
        std::vector<double> v;
        for (const RunRow& r : rows)
          if (!r.failed && !r.nominal() && !r.ns_sweep && r.scenario == s.scenario.name &&
              r.behavior == g.label && r.setting == p.name())
            v.insert(v.end(), r.solve_ms_steps.begin(), r.solve_ms_steps.end());
        g.values.push_back(v);
      }
      spec.groups.push_back(g);
    }
    add("solvetime-" + s.scenario.name, spec.title,
        std::string("Wall time of every plan() call of the Monte Carlo runs (paper fig:time), "
                    "pooled over steps and runs.") +
            (c.hasDeadline() ? " A solve that hits the deadline is retried softened, so a step "
                               "can take up to twice the deadline before the braking fallback."
                             : " No deadline: each solve ends at convergence or Ipopt's "
                               "iteration limit."),
        boxPlotSvg(spec, false), boxPlotSvg(spec, true));
  }
  // Solve time against N_s.
  std::string ns_note;
  {
    LineChartSpec spec;
    spec.title = "DRCMPC solve time per step against N_s";
    spec.x_label = "N_s (training samples per step)";
    spec.y_label = "solve time per step [ms]";
    LineSeries med{"median", {}}, p90{"p90", {}};
    for (int n : c.ns_sweep.samples) {
      PlannerSetting p{PlannerKind::Drcmpc, c.ns_sweep.epsilon, n};
      std::vector<double> v;
      for (const RunRow& r : rows)
        if (!r.failed && r.ns_sweep && r.setting == p.name())
          v.insert(v.end(), r.solve_ms_steps.begin(), r.solve_ms_steps.end());
      if (v.empty()) continue;
      med.points.push_back({static_cast<double>(n), median(v)});
      p90.points.push_back({static_cast<double>(n), quantile(v, 0.9)});
    }
    if (!med.points.empty()) {
      spec.series = {med, p90};
      add("solvetime-ns", spec.title,
          fmt("The N_s sweep: DRCMPC at eps = %g on scenario %s with %s obstacles, %d runs per "
              "N_s, fixture models (trainer/fixture_model.h) of each N_s.",
              c.ns_sweep.epsilon, c.ns_sweep.scenario.c_str(), toString(c.ns_sweep.behavior),
              c.ns_sweep.runs),
          lineChartSvg(spec, false), lineChartSvg(spec, true));
    } else {
      ns_note =
          "This study has no N_s sweep (ns_sweep in the study configuration), so solve time "
          "against N_s is not plotted here: it is measured by bench/plan_bench, with the "
          "results in docs/benchmarks.md of the repository.";
    }
  }

  // Tables.
  Table claim_table{"claims", {"claim", "statement", "evidence (measured)", "verdict"}, {}};
  for (const ClaimResult& r : claims)
    claim_table.rows.push_back({r.id, r.claim, r.evidence, toString(r.verdict)});
  Table mmd_table{"mmd",
                  {"scenario", "behaviours", "n_a", "n_b", "bandwidth l", "MMD (biased)",
                   "MMD^2 (biased)", "MMD^2 (unbiased)"},
                  {}};
  for (const MmdRow& m : mmd)
    mmd_table.rows.push_back(
        {m.scenario_label, m.behavior_a + " vs " + m.behavior_b, std::to_string(m.estimate.n),
         std::to_string(m.estimate.m), fmt("%.4g", m.estimate.length_scale),
         fmt("%.5f", m.estimate.mmd_biased), fmt("%.6f", m.estimate.mmd2_biased),
         m.estimate.mmd2_unbiased ? fmt("%.6f", *m.estimate.mmd2_unbiased) : "-"});
  Table groups{"groups",
               {"scenario", "behaviour", "planner", "runs", "failed", "violations",
                "median min distance [m]", "median ms/step", "p90 ms/step", "deadline steps",
                "fallback steps"},
               {}};
  for (const StudyScenario& s : c.scenarios)
    for (ObstacleBehavior b : c.behaviors)
      for (const PlannerSetting& p : settings) {
        int n = 0, failed = 0, viol = 0, deadline = 0, fallback = 0;
        std::vector<double> d, t;
        for (const RunRow& r : rows) {
          if (r.nominal() || r.ns_sweep || r.scenario != s.scenario.name ||
              r.behavior != toString(b) || r.setting != p.name())
            continue;
          ++n;
          if (r.failed) {
            ++failed;
            continue;
          }
          viol += r.violation;
          deadline += r.deadline_steps;
          if (auto it = r.statuses.find("fallback"); it != r.statuses.end()) fallback += it->second;
          if (r.min_distance_any) d.push_back(*r.min_distance_any);
          t.insert(t.end(), r.solve_ms_steps.begin(), r.solve_ms_steps.end());
        }
        if (n == 0) continue;
        groups.rows.push_back({s.label, toString(b), plannerTitle(p.name()), std::to_string(n),
                               std::to_string(failed), std::to_string(viol),
                               d.empty() ? "-" : fmt("%.3f", median(d)),
                               t.empty() ? "-" : fmt("%.1f", median(t)),
                               t.empty() ? "-" : fmt("%.1f", quantile(t, 0.9)),
                               std::to_string(deadline), std::to_string(fallback)});
      }

  // Study facts.
  int failed = 0;
  for (const RunRow& r : rows) failed += r.failed;
  std::string facts =
      fmt("%d of %d runs present", static_cast<int>(rows.size()), static_cast<int>(all.size()));
  facts += fmt(" (%d failed); %d runs per cell, %d steps per episode, seed %llu", failed, c.runs,
               c.steps, static_cast<unsigned long long>(c.seed));
  std::string model = "none";
  if (manifest->contains("model") && (*manifest)["model"].is_object()) {
    const json& m = (*manifest)["model"];
    model = fmt("%s v%d (N_s = %d, digest %s)", m.value("name", "?").c_str(), m.value("version", 0),
                m.value("n_s", 0), m.value("digest", "?").c_str());
  }
  std::string wall;
  if (timing) {
    wall =
        fmt("Last invocation: %.1f s wall, %d jobs, shard %s, %d runs run, %d kept.",
            timing->value("wall_s", 0.0), timing->value("jobs", 0),
            timing->value("shard", "?").c_str(), timing->value("ran", 0), timing->value("kept", 0));
    const size_t n = timing->contains("history") ? (*timing)["history"].size() : 1;
    if (n > 1)
      wall += fmt(" All %zu recorded invocations: %.1f s wall (killed ones are not recorded).", n,
                  timing->value("total_wall_s", 0.0));
  }
  const std::string deadline =
      c.hasDeadline() ? fmt("%.3g s (wall-clock)", *c.solver_deadline_s)
                      : std::string("none (offline: outcomes depend on the seed alone)");
  const std::string mmd_note =
      "Featurisation: each run's obstacle trajectories (px - px(0), py) over the whole episode, "
      "flattened (all obstacles). Sets: Monte Carlo runs of " +
      [&] {
        std::string s;
        for (const std::string& p : c.mmd_planners) s += (s.empty() ? "" : ", ") + p;
        return s;
      }() +
      "; 'a vs b' compares the even-indexed runs of a with the odd-indexed runs of b (so a vs a "
      "is two independent sets). RBF kernel, bandwidth l by the median heuristic over the "
      "scenario's pooled vectors. MMD (biased) = sqrt of the biased V-statistic MMD^2; the "
      "unbiased U-statistic MMD^2 can be negative.";

  // index.html
  std::string h =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>drcmpc study " +
      html(c.name) +
      "</title>\n<style>\nbody{font-family:Helvetica,Arial,sans-serif;max-width:1100px;margin:2em "
      "auto;padding:0 1em;color:#222}\ntable{border-collapse:collapse;margin:1em "
      "0;font-size:13px}\nth,td{border:1px solid #ccc;padding:4px 8px;text-align:left;vertical-"
      "align:top}\nth{background:#f0f0f0}\ntd.holds{background:#dff0d8}\ntd.fails{background:#"
      "f2dede}\ntd.na{background:#f5f5f5;color:#777}\nfigure{margin:1.5em 0}\nfigcaption{font-"
      "size:13px;color:#444;max-width:900px}\nsvg{max-width:100%;height:auto}\n</style></"
      "head><body>\n";
  h += "<h1>Study " + html(c.name) + "</h1>\n<p>" + html(c.description) + "</p>\n";
  h += "<p>" + html(facts) + ". Model: " + html(model) + ". Solver deadline " + html(deadline) +
       ". " + html(wall) + "</p>\n";
  h += "<h2>Claims of the paper</h2>\n<p>Each verdict is computed from this study's data "
       "(claims: docs/problem.md section 8; criteria: docs/study.md, study/claims.h).</p>\n" +
       htmlTable(claim_table);
  h += "<h2>MMD between obstacle behaviours (tab:divergence)</h2>\n" + htmlTable(mmd_table) +
       "<p>" + html(mmd_note) + "</p>\n";
  h += "<h2>Figures</h2>\n";
  for (const Figure& f : figures)
    h += "<figure id=\"" + f.id + "\">\n" + f.svg_inline + "<figcaption>" + html(f.caption) +
         "</figcaption>\n</figure>\n";
  if (!ns_note.empty()) h += "<p id=\"solvetime-ns-note\">" + html(ns_note) + "</p>\n";
  h += "<h2>Per group</h2>\n" + htmlTable(groups) + "</body></html>\n";

  // report.md
  std::string m = "# Study " + c.name + "\n\n" + c.description + "\n\n" + facts +
                  ". Model: " + model + ". Solver deadline " + deadline + ". " + wall + "\n\n";
  m += "## Claims of the paper\n\nEach verdict is computed from this study's data (claims: "
       "docs/problem.md section 8; criteria: docs/study.md, study/claims.h).\n\n" +
       mdTable(claim_table);
  m += "\n## MMD between obstacle behaviours (tab:divergence)\n\n" + mdTable(mmd_table) + "\n" +
       mmd_note + "\n\n## Figures\n\n";
  ReportResult result;
  for (const Figure& f : figures) {
    const std::string file = f.id + ".svg";
    writeFileAtomically((out / file).string(), f.svg_file);
    result.figures.push_back(file);
    m += "### " + f.title + "\n\n![" + f.title + "](" + file + ")\n\n" + f.caption + "\n\n";
  }
  if (!ns_note.empty()) m += ns_note + "\n\n";
  m += "## Per group\n\n" + mdTable(groups);
  result.index_html = out / "index.html";
  result.markdown = out / "report.md";
  writeFileAtomically(result.index_html.string(), h);
  writeFileAtomically(result.markdown.string(), m);
  result.rows = static_cast<int>(rows.size());
  result.study_runs = static_cast<int>(all.size());
  result.claims = claims;
  return result;
}

}  // namespace drcmpc
