// drcmpc report DIR: the study's report (figures, MMD table, claims) in DIR/report/.
#include <cstdio>

#include "cli/args.h"
#include "cli/commands.h"
#include "study/report/report.h"

namespace drcmpc::cli {

int reportCommand(int argc, char** argv) {
  const Args a = parse(argc, argv, 2, {});
  if (a.positional.size() != 1) usage("report needs exactly one study directory");
  const ReportResult r = writeReport(a.positional[0]);
  std::printf("report of %d of %d runs: %s (and %s, %zu figures)\n", r.rows, r.study_runs,
              r.index_html.c_str(), r.markdown.c_str(), r.figures.size());
  std::printf("%-4s %-15s %s\n", "id", "verdict", "claim");
  for (const ClaimResult& c : r.claims)
    std::printf("%-4s %-15s %s\n", c.id.c_str(), toString(c.verdict), c.claim.c_str());
  return 0;
}

}  // namespace drcmpc::cli
