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
  int http_connections = 0;          // open HTTP connections
  int http_connections_sending = 0;  // of them, waiting for their client to read a response
};

class Metrics {
 public:
  // Upper bounds [s] of the solve-time histogram buckets (+Inf is implicit): Prometheus
  // histograms are in base units (drcmpc_solve_seconds).
  static constexpr std::array<double, 12> kSolveBucketsSeconds = {
      0.0005, 0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1, 2};

  // Every answered request, those the connection gate refused included.
  void httpRequest(const std::string& route, const std::string& method, int status);
  void planResponse(const std::string& source, const std::string& planner,
                    const std::string& status, double solve_ms);
  // A request refused before planning: busy, unknown_model, invalid_request, ...
  void refusal(const std::string& source, const std::string& code);
  void modelEvent();
  std::string render(const MetricsSnapshot& gauges) const;

 private:
  struct Histogram {
    std::array<std::uint64_t, kSolveBucketsSeconds.size()> buckets{};
    std::uint64_t count = 0;
    double sum = 0.0;
  };
  mutable std::mutex mutex_;
  std::map<std::tuple<std::string, std::string, int>, std::uint64_t> http_;
  std::map<std::tuple<std::string, std::string, std::string>, std::uint64_t> plans_;
  std::map<std::pair<std::string, std::string>, std::uint64_t> refusals_;
  std::map<std::string, Histogram> solve_seconds_;  // by planner
  std::uint64_t model_events_ = 0;
};

}  // namespace drcmpc::service
