#pragma once
// Episode logs in JSON Lines (docs/episode-log.md), format "drcmpc-episode/1":
//   {"record": "header", ...}                  what ran: scenario, planner, behaviours, seed, ...
//   {"record": "step", "k", "t_s", "states", "request", "response"}    one per step
//   {"record": "summary", ...}                 distances, violations, statuses, solve times
// "request"/"response" are exactly the plan API's JSON (io/plan_json.h); the service's response
// log writes the same objects in its "plan" records, so one reader serves both.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/sim/episode.h"
#include "io/json_field_error.h"

namespace drcmpc {

inline constexpr const char* kEpisodeFormat = "drcmpc-episode/1";

nlohmann::json episodeHeaderJson(const Episode& e);
nlohmann::json stepRecordJson(const StepRecord& r, const std::vector<std::string>& agent_ids);
nlohmann::json summaryRecordJson(const EpisodeSummary& s,
                                 const std::vector<std::string>& agent_ids);
// The whole log: header, steps, summary, one JSON document per line.
std::string episodeLogText(const Episode& e);
// Writes episodeLogText atomically (a reader never sees half a log).
void writeEpisodeLog(const Episode& e, const std::string& path);

// JSON Lines as read back: complete records, and how many lines were skipped. Only a torn last
// line (a writer killed mid-line) is tolerated; a bad line elsewhere is an error naming it.
struct JsonLines {
  std::vector<nlohmann::json> records;
  int torn_lines = 0;
};
JsonLines parseJsonLines(const std::string& text, const std::string& source);
JsonLines readJsonLinesFile(const std::string& path);

// Agent trajectories of one episode recovered from its records: states[a][k] for agent a
// (the ego first, as in the header's "agents") at step k = 0..steps (the summary's final states
// included when present).
struct EpisodeTrajectories {
  std::vector<std::string> agent_ids;
  std::vector<std::vector<State>> states;
};
// Splits records into episodes (a header starts one) and reads their states. Throws FieldError
// naming the record ("records[12].states.obstacle-1") when a step lacks an agent or a number.
std::vector<EpisodeTrajectories> trajectoriesFromRecords(
    const std::vector<nlohmann::json>& records);

}  // namespace drcmpc
