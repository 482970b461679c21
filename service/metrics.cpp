#include "service/metrics.h"

#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "core/planner/planner.h"

namespace drcmpc::service {
namespace {

// Label values are from fixed sets, but escape anyway: the format breaks on '"' or '\'.
std::string esc(const std::string& v) {
  std::string out;
  for (char c : v) {
    if (c == '\\' || c == '"') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out;
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// Label values a client chooses (the request's planner, an HTTP method) are mapped onto a fixed
// set, with every other value counted as "invalid": a label holding a request's string would
// keep that string, and one more series, for the life of the service (1 MB planner names made
// /metrics grow by a megabyte a request).
std::string plannerLabel(const std::string& planner) {
  try {
    return toString(plannerKindFromName(planner));
  } catch (const std::invalid_argument&) {
    return "invalid";
  }
}

std::string methodLabel(const std::string& method) {
  for (const char* known : {"GET", "HEAD", "POST", "PUT", "PATCH", "DELETE", "OPTIONS"})
    if (method == known) return method;
  return "invalid";
}

}  // namespace

void Metrics::httpRequest(const std::string& route, const std::string& method, int status) {
  if (status < 100 || status > 599) status = 0;
  std::lock_guard<std::mutex> lock(mutex_);
  ++http_[{route, methodLabel(method), status}];
}

void Metrics::planResponse(const std::string& source, const std::string& requested_planner,
                           const std::string& status, double solve_ms) {
  const std::string planner = plannerLabel(requested_planner);
  std::lock_guard<std::mutex> lock(mutex_);
  ++plans_[{source, planner, status}];
  if (status == "invalid") return;
  const double seconds = solve_ms / 1000.0;
  Histogram& h = solve_seconds_[planner];
  for (std::size_t b = 0; b < kSolveBucketsSeconds.size(); ++b)
    if (seconds <= kSolveBucketsSeconds[b]) ++h.buckets[b];
  ++h.count;
  h.sum += seconds;
}

void Metrics::refusal(const std::string& source, const std::string& code) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++refusals_[{source, code}];
}

void Metrics::modelEvent() {
  std::lock_guard<std::mutex> lock(mutex_);
  ++model_events_;
}

std::string Metrics::render(const MetricsSnapshot& g) const {
  std::ostringstream o;
  std::lock_guard<std::mutex> lock(mutex_);
  o << "# HELP drcmpc_http_requests_total HTTP requests answered, by route template, method and "
       "status (requests the connection gate refused included).\n# TYPE drcmpc_http_requests_total "
       "counter\n";
  for (const auto& [k, n] : http_)
    o << "drcmpc_http_requests_total{route=\"" << esc(std::get<0>(k)) << "\",method=\""
      << esc(std::get<1>(k)) << "\",status=\"" << std::get<2>(k) << "\"} " << n << "\n";
  o << "# HELP drcmpc_plan_responses_total Plan responses, by source, planner and plan status.\n"
       "# TYPE drcmpc_plan_responses_total counter\n";
  for (const auto& [k, n] : plans_)
    o << "drcmpc_plan_responses_total{source=\"" << esc(std::get<0>(k)) << "\",planner=\""
      << esc(std::get<1>(k)) << "\",status=\"" << esc(std::get<2>(k)) << "\"} " << n << "\n";
  o << "# HELP drcmpc_plan_refusals_total Plan requests refused before planning, by source and "
       "error code.\n# TYPE drcmpc_plan_refusals_total counter\n";
  for (const auto& [k, n] : refusals_)
    o << "drcmpc_plan_refusals_total{source=\"" << esc(k.first) << "\",code=\"" << esc(k.second)
      << "\"} " << n << "\n";
  o << "# HELP drcmpc_solve_seconds Planner wall time per request (a response's solve_ms) in "
       "seconds.\n# TYPE drcmpc_solve_seconds histogram\n";
  for (const auto& [planner, h] : solve_seconds_) {
    for (std::size_t b = 0; b < kSolveBucketsSeconds.size(); ++b)
      o << "drcmpc_solve_seconds_bucket{planner=\"" << esc(planner) << "\",le=\""
        << num(kSolveBucketsSeconds[b]) << "\"} " << h.buckets[b] << "\n";
    o << "drcmpc_solve_seconds_bucket{planner=\"" << esc(planner) << "\",le=\"+Inf\"} " << h.count
      << "\n";
    o << "drcmpc_solve_seconds_sum{planner=\"" << esc(planner) << "\"} " << num(h.sum) << "\n";
    o << "drcmpc_solve_seconds_count{planner=\"" << esc(planner) << "\"} " << h.count << "\n";
  }
  o << "# HELP drcmpc_queue_depth Plan requests waiting for a worker.\n"
       "# TYPE drcmpc_queue_depth gauge\ndrcmpc_queue_depth "
    << g.queue_depth << "\n";
  o << "# HELP drcmpc_queue_capacity Waiting requests beyond which requests are refused.\n"
       "# TYPE drcmpc_queue_capacity gauge\ndrcmpc_queue_capacity "
    << g.queue_capacity << "\n";
  o << "# HELP drcmpc_workers Planner threads.\n# TYPE drcmpc_workers gauge\ndrcmpc_workers "
    << g.workers << "\n";
  o << "# HELP drcmpc_worker_restarts_total Planner processes restarted after they died.\n"
       "# TYPE drcmpc_worker_restarts_total counter\ndrcmpc_worker_restarts_total "
    << g.worker_restarts << "\n";
  o << "# HELP drcmpc_http_connections Open HTTP connections.\n"
       "# TYPE drcmpc_http_connections gauge\ndrcmpc_http_connections "
    << g.http_connections << "\n";
  o << "# HELP drcmpc_http_connections_sending Open HTTP connections whose response waits for "
       "the client to read it.\n"
       "# TYPE drcmpc_http_connections_sending gauge\ndrcmpc_http_connections_sending "
    << g.http_connections_sending << "\n";
  o << "# HELP drcmpc_model_active_version Active version of each model.\n"
       "# TYPE drcmpc_model_active_version gauge\n";
  for (const auto& [name, v] : g.active_versions)
    o << "drcmpc_model_active_version{model=\"" << esc(name) << "\"} " << v << "\n";
  o << "# HELP drcmpc_model_events_total Model activations published.\n"
       "# TYPE drcmpc_model_events_total counter\ndrcmpc_model_events_total "
    << model_events_ << "\n";
  o << "# HELP drcmpc_log_seq Sequence number of the newest response-log record.\n"
       "# TYPE drcmpc_log_seq gauge\ndrcmpc_log_seq "
    << g.log_seq << "\n";
  o << "# HELP drcmpc_jobs Training jobs remembered, by state.\n# TYPE drcmpc_jobs gauge\n";
  for (const auto& [state, n] : g.jobs_by_state)
    o << "drcmpc_jobs{state=\"" << esc(state) << "\"} " << n << "\n";
  return o.str();
}

}  // namespace drcmpc::service
