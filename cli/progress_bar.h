#pragma once
// A progress bar on stderr: redrawn in place on a terminal, one line per 10% otherwise (logs).
#include <unistd.h>
#include <cstdio>
#include <string>

namespace drcmpc::cli {

class ProgressBar {
 public:
  ProgressBar() : tty_(isatty(fileno(stderr)) != 0) {}
  // fraction in [0, 1]; detail e.g. "generating data 12/100".
  void update(double fraction, const std::string& detail) {
    const int percent = static_cast<int>(fraction * 100.0 + 1e-9);
    if (!tty_) {
      if (percent / 10 == last_decile_ && detail.substr(0, 8) == last_stage_) return;
      last_decile_ = percent / 10;
      last_stage_ = detail.substr(0, 8);
      std::fprintf(stderr, "%3d%% %s\n", percent, detail.c_str());
      return;
    }
    const int width = 30, filled = std::min(width, percent * width / 100);
    std::fprintf(stderr, "\r[%s%s] %3d%% %-40s", std::string(filled, '#').c_str(),
                 std::string(width - filled, '.').c_str(), percent, detail.c_str());
    if (percent >= 100) std::fputc('\n', stderr);
    std::fflush(stderr);
  }

 private:
  bool tty_;
  int last_decile_ = -1;
  std::string last_stage_;
};

}  // namespace drcmpc::cli
