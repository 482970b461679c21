#include "io/episode_log.h"

#include <fstream>
#include <sstream>

#include "io/json_read.h"
#include "io/model_json.h"
#include "io/plan_json.h"

namespace drcmpc {
namespace {

using nlohmann::json;

json stateArray(const State& x) { return {x[kPx], x[kPy], x[kTheta], x[kV]}; }

json statesObject(const std::vector<State>& x, const std::vector<std::string>& ids) {
  json j = json::object();
  for (size_t a = 0; a < x.size() && a < ids.size(); ++a) j[ids[a]] = stateArray(x[a]);
  return j;
}

State stateFrom(const json& j, const std::string& field) {
  if (!j.is_array() || j.size() != 4)
    throw FieldError(field, "must be an array [px, py, theta, v]");
  State x;
  for (int k = 0; k < 4; ++k)
    x[k] = json_read::toNumber(j[k], field + "[" + std::to_string(k) + "]");
  return x;
}

}  // namespace

json episodeHeaderJson(const Episode& e) {
  json j = {{"record", "header"},     {"format", kEpisodeFormat},
            {"scenario", e.scenario}, {"planner", e.planner},
            {"agents", e.agent_ids},  {"behaviors", e.behaviors},
            {"seed", e.seed},         {"dt_s", e.dt},
            {"d_safe_m2", e.d_safe},  {"steps", e.steps.size()}};
  if (e.epsilon_from_model)
    j["epsilon"] = "model";
  else if (e.epsilon)
    j["epsilon"] = *e.epsilon;
  else
    j["epsilon"] = nullptr;
  j["model"] = e.model_name.empty() ? json(nullptr)
                                    : json{{"name", e.model_name}, {"version", e.model_version}};
  return j;
}

json stepRecordJson(const StepRecord& r, const std::vector<std::string>& ids) {
  return {{"record", "step"},
          {"k", r.k},
          {"t_s", r.t},
          {"states", statesObject(r.states, ids)},
          {"request", toJson(r.request)},
          {"response", toJson(r.response)}};
}

json summaryRecordJson(const EpisodeSummary& s, const std::vector<std::string>& ids) {
  json min_d = json::object(), first = json::object();
  for (size_t o = 0; o < s.min_distance.size() && o + 1 < ids.size(); ++o) {
    min_d[ids[o + 1]] = s.min_distance[o];
    first[ids[o + 1]] = s.first_violation_t[o] ? json(*s.first_violation_t[o]) : json(nullptr);
  }
  return {{"record", "summary"},
          {"steps", s.steps},
          {"min_distance_m", min_d},
          {"first_violation_t_s", first},
          {"violation", s.violation},
          {"statuses", s.statuses},
          {"solve_ms",
           {{"median", s.solve_ms_median}, {"p90", s.solve_ms_p90}, {"max", s.solve_ms_max}}},
          {"iterations_median", s.iterations_median},
          {"final_states", statesObject(s.final_states, ids)}};
}

std::string episodeLogText(const Episode& e) {
  std::string out = episodeHeaderJson(e).dump() + "\n";
  for (const StepRecord& r : e.steps) out += stepRecordJson(r, e.agent_ids).dump() + "\n";
  out += summaryRecordJson(e.summary, e.agent_ids).dump() + "\n";
  return out;
}

void writeEpisodeLog(const Episode& e, const std::string& path) {
  writeFileAtomically(path, episodeLogText(e));
}

JsonLines parseJsonLines(const std::string& text, const std::string& source) {
  JsonLines out;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  const bool ends_with_newline = !text.empty() && text.back() == '\n';
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    try {
      out.records.push_back(json_read::parseStrict(line));
    } catch (const json::parse_error& e) {
      // Only the last line, unterminated, can be a torn write.
      if (in.peek() == EOF && !ends_with_newline) {
        ++out.torn_lines;
        break;
      }
      throw FieldError(source + ":" + std::to_string(number), std::string("not JSON: ") + e.what());
    } catch (const FieldError& e) {
      throw FieldError(source + ":" + std::to_string(number), e.what());
    }
  }
  return out;
}

JsonLines readJsonLinesFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FieldError("file", "cannot open '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseJsonLines(ss.str(), path);
}

std::vector<EpisodeTrajectories> trajectoriesFromRecords(const std::vector<json>& records) {
  std::vector<EpisodeTrajectories> out;
  for (size_t n = 0; n < records.size(); ++n) {
    const json& r = records[n];
    const std::string f = "records[" + std::to_string(n) + "]";
    if (!r.is_object() || !r.contains("record") || !r["record"].is_string())
      throw FieldError(f + ".record", "is missing");
    const std::string kind = r["record"].get<std::string>();
    if (kind == "header") {
      if (!r.contains("format") || r["format"] != kEpisodeFormat)
        throw FieldError(f + ".format", std::string("must be \"") + kEpisodeFormat + "\"");
      if (!r.contains("agents") || !r["agents"].is_array() || r["agents"].empty())
        throw FieldError(f + ".agents", "must be a non-empty array of agent ids");
      EpisodeTrajectories t;
      for (const json& id : r["agents"])
        t.agent_ids.push_back(json_read::string(id, f + ".agents"));
      t.states.resize(t.agent_ids.size());
      out.push_back(std::move(t));
      continue;
    }
    if (kind != "step" && kind != "summary") continue;  // other record kinds carry no states
    if (out.empty()) throw FieldError(f, "a " + kind + " record before any header");
    EpisodeTrajectories& t = out.back();
    const char* key = kind == "step" ? "states" : "final_states";
    if (!r.contains(key) || !r[key].is_object()) {
      if (kind == "summary") continue;
      throw FieldError(f + ".states", "is missing");
    }
    for (size_t a = 0; a < t.agent_ids.size(); ++a) {
      const std::string g = f + "." + key + "." + t.agent_ids[a];
      if (!r[key].contains(t.agent_ids[a])) throw FieldError(g, "is missing");
      t.states[a].push_back(stateFrom(r[key][t.agent_ids[a]], g));
    }
  }
  return out;
}

}  // namespace drcmpc
