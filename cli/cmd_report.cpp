// drcmpc report DIR: the study's report (figures, MMD table, claims) in DIR/report/.
#include <cstdio>
#include <map>
#include <string>
#include <vector>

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
  // The dial's claims, a line each: 3a's verdict, and at how many epsilons 1c, 6b and V hold.
  std::map<std::string, std::map<std::string, std::pair<int, int>>> by_line;  // held, judged
  std::vector<std::string> order;
  for (const ClaimResult& c : r.dial_claims) {
    if (!by_line.count(c.line)) order.push_back(c.line);
    auto& [held, judged] = by_line[c.line][c.id];
    if (c.verdict == Verdict::NotEvaluated) continue;
    ++judged;
    held += c.verdict == Verdict::Holds;
  }
  for (const std::string& line : order) {
    std::printf("dial %s:", line.c_str());
    for (const char* id : {"3a", "S", "1c", "6b", "V"}) {
      const auto [held, judged] = by_line[line][id];
      std::printf(" %s %d/%d", id, held, judged);
    }
    std::printf(" (holding/judged; 3a and S over the line, the others per epsilon)\n");
  }
  return 0;
}

}  // namespace drcmpc::cli
