#include "cli/study_progress.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>

namespace drcmpc::cli {

std::string formatDuration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const long t = std::lround(s);
  char buf[32];
  if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  else if (t >= 60)
    std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  else
    std::snprintf(buf, sizeof buf, "%lds", t);
  return buf;
}

StudyProgress::StudyProgress(const StudyConfig& config, int jobs, std::FILE* out)
    : config_(config), jobs_(std::max(1, jobs)), out_(out), tty_(isatty(fileno(out)) != 0) {
  t0_ = last_draw_ = std::chrono::steady_clock::now();
}

std::string StudyProgress::classOf(const RunSpec& r) const {
  return std::string(toString(r.setting.planner)) + "/" +
         std::to_string(config_.scenarios[r.scenario].scenario.obstacles.size()) + "/" +
         std::to_string(r.setting.ns.value_or(0));
}

void StudyProgress::start(const std::vector<RunSpec>& todo, int kept) {
  total_ = static_cast<int>(todo.size());
  kept_ = kept;
  for (const RunSpec& r : todo) {
    ++remaining_[classOf(r)];
    weight_[classOf(r)] = runCostWeight(config_, r);
  }
  std::fprintf(out_, "study %s: %d runs to do, %d kept from before, %d jobs\n",
               config_.name.c_str(), total_, kept_, jobs_);
  draw(true);
}

double StudyProgress::secondsLeft() const {
  double sec = 0.0, weight = 0.0;
  for (const auto& [cls, s] : seen_) {
    sec += s.first;
    weight += weight_.at(cls) * s.second;
  }
  if (weight <= 0.0) return NAN;
  double left = 0.0;
  for (const auto& [cls, n] : remaining_) {
    auto it = seen_.find(cls);
    left += n * (it != seen_.end() ? it->second.first / it->second.second
                                   : weight_.at(cls) * sec / weight);
  }
  return left / jobs_;
}

void StudyProgress::done(const RunOutcome& o) {
  const std::string cls = classOf(*o.spec);
  --remaining_[cls];
  auto& s = seen_[cls];
  s.first += o.seconds;
  ++s.second;
  ++finished_;
  if (o.failed) {
    ++failed_;
    if (tty_ && drawn_) std::fputc('\n', out_);
    std::fprintf(out_, "run %s failed: %s\n", o.spec->key.c_str(), o.error.c_str());
    drawn_ = false;
  }
  draw(false);
}

void StudyProgress::draw(bool force) {
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_draw_).count();
  const double elapsed = std::chrono::duration<double>(now - t0_).count();
  const bool last = finished_ == total_;
  if (tty_) {
    if (!force && !last && since < 0.2) return;
  } else {
    const int step = std::max(1, total_ / 20);
    if (!force && !last && finished_ / step == last_printed_ && since < 30.0) return;
    last_printed_ = finished_ / step;
  }
  last_draw_ = now;
  const int width = 30;
  const int filled = total_ > 0 ? width * finished_ / total_ : width;
  std::string bar(static_cast<size_t>(filled), '#');
  bar.resize(width, '.');
  std::fprintf(out_, "%s[%s] %d/%d runs, %d failed, %s elapsed, %s left%s", tty_ ? "\r" : "",
               bar.c_str(), finished_, total_, failed_, formatDuration(elapsed).c_str(),
               last ? "0s" : formatDuration(secondsLeft()).c_str(), tty_ ? "   " : "\n");
  std::fflush(out_);
  drawn_ = true;
}

void StudyProgress::finish() {
  if (tty_ && drawn_) std::fputc('\n', out_);
  std::fflush(out_);
}

}  // namespace drcmpc::cli
