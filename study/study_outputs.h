#pragma once
// The files of a study directory (docs/study.md, "Outputs"):
//   study.json        the manifest (study/study_manifest.h)
//   runs/<key>.jsonl  each run's episode log (docs/episode-log.md), written atomically
//   rows/<key>.json   each run's row with its detail fields (study/run_row.h), written after
//                     the log; a failed run has a row and no log
//   summary.csv       one row per run present, sorted by key (timing columns last but one)
//   summary.json      the same rows as JSON: {"format", "study", "complete", "rows": [...]}
//   mmd.csv           the MMD table (study/mmd_table.h), once every run of the study is present
//   timing.json       wall time of the last invocation (not part of the results)
// summary.* and mmd.csv are functions of the rows alone: rebuilt from rows/ after every
// invocation and merge, so an interrupted, resumed or sharded study ends with the same files.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "study/mmd_table.h"
#include "study/run_plan.h"
#include "study/run_row.h"

namespace drcmpc {

inline constexpr const char* kSummaryFormat = "drcmpc-study-summary/1";

std::filesystem::path runLogPath(const std::filesystem::path& dir, const std::string& key);
std::filesystem::path runRowPath(const std::filesystem::path& dir, const std::string& key);

std::string summaryCsv(const std::vector<RunRow>& rows);
nlohmann::json summaryJson(const StudyConfig& c, const std::vector<RunRow>& rows, bool complete);
std::string mmdCsv(const std::vector<MmdRow>& rows);

// The rows present in dir for the given runs, in their order: a row counts when its log parses
// (or, for a failed run, when its row says so). Rows that do not parse are left out.
std::vector<RunRow> readRows(const std::filesystem::path& dir, const std::vector<RunSpec>& runs);

// Writes summary.csv and summary.json for rows (sorted by key), and mmd.csv if complete; removes
// a stale mmd.csv otherwise. Each file atomically.
void writeStudyOutputs(const std::filesystem::path& dir, const StudyConfig& c,
                       std::vector<RunRow> rows, bool complete);

}  // namespace drcmpc
