#pragma once
// The study's progress on stderr: runs done of those to do, failures, elapsed time and an
// estimate of the time left. On a terminal one line is redrawn in place (at most 5 times a
// second); otherwise (a log file, CI) a line is printed every 5% of the runs or every 30 s.
//
// Time left: runs differ in cost by two orders of magnitude (DRCMPC with two obstacles against
// NMPC with one), so each remaining run is estimated by the mean wall time of finished runs of
// its class (planner kind, obstacle count), or, for a class not seen yet, by the finished runs'
// seconds per unit of runCostWeight; the sum is divided by the number of workers.
#include <chrono>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "study/study_runner.h"

namespace drcmpc::cli {

class StudyProgress {
 public:
  StudyProgress(const StudyConfig& config, int jobs, std::FILE* out = stderr);
  void start(const std::vector<RunSpec>& todo, int kept);
  void done(const RunOutcome& outcome);
  void finish();

 private:
  std::string classOf(const RunSpec& r) const;
  double secondsLeft() const;
  void draw(bool force);

  const StudyConfig& config_;
  int jobs_;
  std::FILE* out_;
  bool tty_;
  std::chrono::steady_clock::time_point t0_, last_draw_;
  std::map<std::string, int> remaining_;                // class -> runs left
  std::map<std::string, double> weight_;                // class -> cost weight
  std::map<std::string, std::pair<double, int>> seen_;  // class -> (seconds, runs)
  int total_ = 0, finished_ = 0, failed_ = 0, kept_ = 0, last_printed_ = -1;
  bool drawn_ = false;
};

std::string formatDuration(double seconds);

}  // namespace drcmpc::cli
