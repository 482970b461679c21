#include "study/study_outputs.h"

#include <algorithm>
#include <fstream>
#include <sstream>

#include "io/atomic_file.h"
#include "io/json_read.h"

namespace drcmpc {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

// Numbers as JSON writes them: the shortest text that reads back to the same double.
std::string num(double v) { return json(v).dump(); }
std::string num(const std::optional<double>& v) { return v ? num(*v) : ""; }

std::string csvText(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

int statusCount(const RunRow& r, const char* status) {
  auto it = r.statuses.find(status);
  return it == r.statuses.end() ? 0 : it->second;
}

}  // namespace

fs::path runLogPath(const fs::path& dir, const std::string& key) {
  return dir / "runs" / (key + ".jsonl");
}

fs::path runRowPath(const fs::path& dir, const std::string& key) {
  return dir / "rows" / (key + ".json");
}

std::string summaryCsv(const std::vector<RunRow>& rows) {
  size_t n_obs = 0;
  for (const RunRow& r : rows) n_obs = std::max(n_obs, r.obstacle_ids.size());
  std::ostringstream out;
  out << "key,scenario_label,scenario,setting,planner,epsilon,n_s,behavior,run,nominal,seed,"
         "failed,steps,violation,min_distance_any_m,lane_change_t_s";
  for (size_t o = 1; o <= n_obs; ++o) {
    const std::string p = "obs" + std::to_string(o) + "_";
    out << "," << p << "id," << p << "px0," << p << "py0," << p << "theta0," << p << "v0," << p
        << "min_distance_m," << p << "first_violation_t_s";
  }
  out << ",status_solved,status_solved_soft,status_fallback,status_invalid,deadline_steps,"
         "iterations_median,solve_ms_median,solve_ms_p90,solve_ms_max,error\n";
  for (const RunRow& r : rows) {
    out << r.key << "," << r.scenario_label << "," << r.scenario << "," << r.setting.name() << ","
        << toString(r.setting.planner) << "," << num(r.setting.epsilon) << ","
        << (r.n_s ? std::to_string(*r.n_s) : "") << "," << r.behavior << "," << r.run << ","
        << (r.nominal() ? "true" : "false") << "," << r.seed << "," << (r.failed ? "true" : "false")
        << "," << r.steps << "," << (r.violation ? "true" : "false") << ","
        << num(r.min_distance_any) << "," << num(r.lane_change_t);
    for (size_t o = 0; o < n_obs; ++o) {
      const bool has = o < r.obstacle_initial.size();
      out << "," << (o < r.obstacle_ids.size() ? r.obstacle_ids[o] : "");
      for (int k = 0; k < 4; ++k) out << "," << (has ? num(r.obstacle_initial[o][k]) : "");
      out << "," << (o < r.min_distance.size() ? num(r.min_distance[o]) : "") << ","
          << (o < r.first_violation_t.size() ? num(r.first_violation_t[o]) : "");
    }
    out << "," << statusCount(r, "solved") << "," << statusCount(r, "solved_soft") << ","
        << statusCount(r, "fallback") << "," << statusCount(r, "invalid") << "," << r.deadline_steps
        << "," << num(r.iterations_median) << "," << num(r.solve_ms_median) << ","
        << num(r.solve_ms_p90) << "," << num(r.solve_ms_max) << "," << csvText(r.error) << "\n";
  }
  return out.str();
}

json summaryJson(const StudyConfig& c, const std::vector<RunRow>& rows, bool complete) {
  json list = json::array();
  for (const RunRow& r : rows) list.push_back(toJson(r, false));
  return {{"format", kSummaryFormat}, {"study", c.name}, {"complete", complete}, {"rows", list}};
}

std::string mmdCsv(const std::vector<MmdRow>& rows) {
  std::ostringstream out;
  out << "scenario_label,scenario,behavior_a,behavior_b,n_a,n_b,length_scale,mmd2_biased,"
         "mmd_biased,mmd2_unbiased,planners\n";
  for (const MmdRow& m : rows)
    out << m.scenario_label << "," << m.scenario << "," << m.behavior_a << "," << m.behavior_b
        << "," << m.estimate.n << "," << m.estimate.m << "," << num(m.estimate.length_scale) << ","
        << num(m.estimate.mmd2_biased) << "," << num(m.estimate.mmd_biased) << ","
        << num(m.estimate.mmd2_unbiased) << "," << m.planners << "\n";
  return out.str();
}

std::vector<RunRow> readRows(const fs::path& dir, const std::vector<RunSpec>& runs) {
  std::vector<RunRow> out;
  for (const RunSpec& s : runs) {
    const fs::path file = runRowPath(dir, s.key);
    std::error_code ec;
    if (!fs::exists(file, ec)) continue;
    try {
      RunRow r = runRowFromJson(json_read::parseFile(file.string()), s);
      if (!r.failed && !fs::exists(runLogPath(dir, s.key), ec)) continue;
      out.push_back(std::move(r));
    } catch (const std::exception&) {
      // A row that does not read is as good as absent: the run is redone or reported missing.
    }
  }
  return out;
}

void writeStudyOutputs(const fs::path& dir, const StudyConfig& c, std::vector<RunRow> rows,
                       bool complete) {
  std::sort(rows.begin(), rows.end(),
            [](const RunRow& a, const RunRow& b) { return a.key < b.key; });
  writeFileAtomically((dir / "summary.csv").string(), summaryCsv(rows));
  writeFileAtomically((dir / "summary.json").string(),
                      summaryJson(c, rows, complete).dump(1) + "\n");
  const fs::path mmd = dir / "mmd.csv";
  if (complete) {
    writeFileAtomically(mmd.string(), mmdCsv(mmdTable(c, rows)));
  } else {
    std::error_code ec;
    fs::remove(mmd, ec);
  }
}

}  // namespace drcmpc
