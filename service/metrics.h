#pragma once
// Counters for GET /metrics (Prometheus text format 0.0.4). Labels come from small fixed sets
// (route templates, methods, statuses, planners, sources), never from request contents, so the
// number of series stays bounded however many clients there are.
#include <array>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <tuple>

namespace drcmpc::service {

// Values of the gauges, read when /metrics is asked for.
struct MetricsSnapshot {
  std::size_t queue_depth = 0;
  std::size_t queue_capacity = 0;
  int workers = 0;
  std::map<std::string, int> active_versions;
  std::uint64_t log_seq = 0;
  std::map<std::string, int> jobs_by_state;
  std::uint64_t worker_restarts = 0;
};

class Metrics {
 public:
  // Upper bounds [ms] of the solve-time histogram buckets (+Inf is implicit).
  static constexpr std::array<double, 12> kSolveBucketsMs = {0.5, 1,   2,   5,   10,   20,
                                                             50,  100, 200, 500, 1000, 2000};

  void httpRequest(const std::string& route, const std::string& method, int status);
  void planResponse(const std::string& source, const std::string& planner,
                    const std::string& status, double solve_ms);
  // A request refused before planning: busy, unknown_model, invalid_request, ...
  void refusal(const std::string& source, const std::string& code);
  void modelEvent();
  std::string render(const MetricsSnapshot& gauges) const;

 private:
  struct Histogram {
    std::array<std::uint64_t, kSolveBucketsMs.size()> buckets{};
    std::uint64_t count = 0;
    double sum = 0.0;
  };
  mutable std::mutex mutex_;
  std::map<std::tuple<std::string, std::string, int>, std::uint64_t> http_;
  std::map<std::tuple<std::string, std::string, std::string>, std::uint64_t> plans_;
  std::map<std::pair<std::string, std::string>, std::uint64_t> refusals_;
  std::map<std::string, Histogram> solve_ms_;  // by planner
  std::uint64_t model_events_ = 0;
};

}  // namespace drcmpc::service
