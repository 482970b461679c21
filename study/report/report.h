#pragma once
// drcmpc report DIR: a self-contained report of a study directory, written to DIR/report/:
//   index.html   every figure inline (SVG), the tables; opens from disk, no server, no network
//   report.md    the same tables, the figures as the SVG files beside it
//   *.svg        the figures: traj-<scenario>, mindist-<scenario>-<obstacle>,
//                solvetime-<scenario>, solvetime-ns (when the study has an N_s sweep),
//                dial-distance-<scenario>-<behaviour> and dial-fallback-<scenario>-<behaviour>
//                (when the study has a dial)
// Everything is computed from the directory's rows and logs (claims included: study/claims.h).
#include <filesystem>
#include <string>
#include <vector>

#include "study/claims.h"

namespace drcmpc {

struct ReportResult {
  std::filesystem::path index_html, markdown;
  std::vector<std::string> figures;  // file names in DIR/report/
  int rows = 0;                      // runs present
  int study_runs = 0;
  std::vector<ClaimResult> claims;
  std::vector<ClaimResult> dial_claims;  // evaluateDialClaims
};

// Throws FieldError ("DIR: ...") when dir holds no study.
ReportResult writeReport(const std::filesystem::path& dir);

}  // namespace drcmpc
