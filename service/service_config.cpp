#include "service/service_config.h"
#include "io/json_read.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

namespace drcmpc::service {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

// Reads the fields of one JSON object, naming each by its dotted path, and rejects the fields
// it was not asked for (finish()).
class Section {
 public:
  Section(const json& j, std::string path) : j_(j), path_(std::move(path)) {
    if (!j_.is_object()) throw FieldError(path_.empty() ? "config" : path_, "must be an object");
  }
  std::string name(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  const json* find(const std::string& key) {
    seen_.insert(key);
    auto it = j_.find(key);
    return it == j_.end() ? nullptr : &*it;
  }
  void integer(const std::string& key, int& out, long long lo, long long hi) {
    if (const json* v = find(key)) {
      if (!v->is_number_integer() || v->get<long long>() < lo || v->get<long long>() > hi)
        throw FieldError(name(key), "must be an integer in [" + std::to_string(lo) + ", " +
                                        std::to_string(hi) + "]");
      out = static_cast<int>(v->get<long long>());
    }
  }
  void size(const std::string& key, std::size_t& out, long long lo, long long hi) {
    if (const json* v = find(key)) {
      if (!v->is_number_integer() || v->get<long long>() < lo || v->get<long long>() > hi)
        throw FieldError(name(key), "must be an integer in [" + std::to_string(lo) + ", " +
                                        std::to_string(hi) + "]");
      out = static_cast<std::size_t>(v->get<long long>());
    }
  }
  void boolean(const std::string& key, bool& out) {
    if (const json* v = find(key)) {
      if (!v->is_boolean()) throw FieldError(name(key), "must be true or false");
      out = v->get<bool>();
    }
  }
  void string(const std::string& key, std::string& out, bool allow_empty = true) {
    if (const json* v = find(key)) {
      if (!v->is_string()) throw FieldError(name(key), "must be a string");
      out = v->get<std::string>();
      if (!allow_empty && out.empty()) throw FieldError(name(key), "must not be empty");
    }
  }
  // A number in (0, hi].
  void positive(const std::string& key, double& out, double hi) {
    if (const json* v = find(key)) {
      if (!v->is_number() || !(v->get<double>() > 0.0) || v->get<double>() > hi) {
        char text[32];
        std::snprintf(text, sizeof text, "%g", hi);
        throw FieldError(name(key), std::string("must be a number in (0, ") + text + "]");
      }
      out = v->get<double>();
    }
  }
  const json* object(const std::string& key) {
    const json* v = find(key);
    if (v && !v->is_object()) throw FieldError(name(key), "must be an object");
    return v;
  }
  void finish() const {
    for (auto it = j_.begin(); it != j_.end(); ++it)
      if (!seen_.count(it.key()) && it.key() != "comment")
        throw FieldError(name(it.key()), "is not a known configuration field");
  }

 private:
  const json& j_;
  std::string path_;
  std::set<std::string> seen_;
};

std::string resolve(const std::string& base, const std::string& p) {
  if (p.empty() || fs::path(p).is_absolute()) return p;
  return (fs::path(base) / p).lexically_normal().string();
}

}  // namespace

int ServiceConfig::effectiveWorkers() const {
  if (workers > 0) return workers;
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(n);
}

ServiceConfig serviceConfigFromJson(const json& j, const std::string& base_dir) {
  ServiceConfig c;
  Section top(j, "");
  if (const json* h = top.object("http")) {
    Section s(*h, "http");
    s.string("host", c.http.host, false);
    s.integer("port", c.http.port, 0, 65535);
    s.integer("threads", c.http.threads, 1, 1024);
    s.size("body_limit_bytes", c.http.body_limit_bytes, 1024, 1ll << 30);
    s.integer("max_json_depth", c.http.max_json_depth, 2, 1000);
    s.integer("keep_alive_max_count", c.http.keep_alive_max_count, 1, 1 << 30);
    s.integer("request_timeout_ms", c.http.request_timeout_ms, 100, 600000);
    s.integer("idle_timeout_ms", c.http.idle_timeout_ms, 100, 3600000);
    // Each connection is a file descriptor; past about 1000 the process runs out of them.
    s.integer("max_connections", c.http.max_connections, 1, 900);
    s.integer("max_connections_per_peer", c.http.max_connections_per_peer, 1, 900);
    s.size("max_header_bytes", c.http.max_header_bytes, 1024, 1 << 20);
    s.string("capture_file", c.http.capture_file);
    s.size("max_json_values", c.http.max_json_values, 1000, 100000000);
    s.size("max_json_containers", c.http.max_json_containers, 100, 100000000);
    s.string("at_peer_cap", c.http.at_peer_cap, false);
    if (c.http.at_peer_cap != "replace_oldest_waiting" && c.http.at_peer_cap != "refuse")
      throw FieldError("http.at_peer_cap", "must be \"replace_oldest_waiting\" or \"refuse\"");
    s.integer("send_timeout_ms", c.http.send_timeout_ms, 100, 600000);
    s.size("max_buffered_response_bytes", c.http.max_buffered_response_bytes, 0, 1ll << 34);
    s.integer("shutdown_grace_ms", c.http.shutdown_grace_ms, 0, 60000);
    if (const json* t = s.find("token"); t && !t->is_null()) {
      if (!t->is_string() || t->get<std::string>().size() < 8)
        throw FieldError("http.token", "must be null or a string of at least 8 characters");
      c.http.token = t->get<std::string>();
    }
    s.finish();
  }
  if (const json* d = top.object("dds")) {
    Section s(*d, "dds");
    s.boolean("enabled", c.dds.enabled);
    s.integer("domain", c.dds.domain, 0, 232);
    s.string("profile", c.dds.profile, false);
    s.finish();
  }
  if (const json* m = top.object("models")) {
    Section s(*m, "models");
    s.string("store", c.models.store, false);
    s.string("default", c.models.default_name, false);
    s.string("seed_file", c.models.seed_file);
    s.boolean("create_default", c.models.create_default);
    s.finish();
  }
  if (const json* l = top.object("log")) {
    Section s(*l, "log");
    s.string("dir", c.log.dir, false);
    s.size("rotate_bytes", c.log.rotate_bytes, 4096, 1ll << 40);
    s.size("max_page_bytes", c.log.max_page_bytes, 1024, 1ll << 30);
    s.finish();
  }
  if (const json* b = top.object("request_bounds")) {
    Section s(*b, "request_bounds");
    using L = RequestLimits;
    RequestBounds& r = c.request_bounds;
    // Each may tighten the planner's own bound, never loosen it (the planner checks that too).
    s.positive("max_position_m", r.max_position, L::kMaxPosition);
    s.positive("max_obstacle_distance_m", r.max_obstacle_distance, L::kMaxObstacleDistance);
    s.positive("max_obstacle_speed_mps", r.max_obstacle_speed, L::kMaxObstacleSpeed);
    s.positive("max_epsilon", r.max_epsilon, L::kMaxEpsilon);
    s.positive("max_d_safe_m2", r.max_d_safe, L::kMaxDSafe);
    if (const json* v = s.find("min_alpha")) {
      static_assert(L::kMinAlpha == 1e-9, "the message below names the bound");
      if (!v->is_number() || v->get<double>() < L::kMinAlpha || v->get<double>() >= 0.5)
        throw FieldError("request_bounds.min_alpha", "must be a number in [1e-9, 0.5)");
      r.min_alpha = v->get<double>();
    }
    s.finish();
  }
  top.integer("workers", c.workers, 0, 256);
  top.integer("queue_capacity", c.queue_capacity, 1, 1000000);
  top.string("planner_config", c.planner_config);
  top.string("dashboard_dir", c.dashboard_dir);
  top.integer("max_jobs_kept", c.max_jobs_kept, 1, 100000);
  top.integer("max_jobs_waiting", c.max_jobs_waiting, 1, 1000);
  top.string("training_base_dir", c.training_base_dir, false);
  top.string("training_files_dir", c.training_files_dir, false);
  top.finish();

  c.http.capture_file = resolve(base_dir, c.http.capture_file);
  c.dds.profile = resolve(base_dir, c.dds.profile);
  c.models.store = resolve(base_dir, c.models.store);
  c.models.seed_file = resolve(base_dir, c.models.seed_file);
  c.log.dir = resolve(base_dir, c.log.dir);
  c.planner_config = resolve(base_dir, c.planner_config);
  c.dashboard_dir = resolve(base_dir, c.dashboard_dir);
  c.training_base_dir = resolve(base_dir, c.training_base_dir);
  c.training_files_dir = resolve(base_dir, c.training_files_dir);
  if (c.dds.enabled && !fs::is_regular_file(c.dds.profile))
    throw FieldError("dds.profile", "'" + c.dds.profile + "' is not a readable file");
  if (!c.planner_config.empty() && !fs::is_regular_file(c.planner_config))
    throw FieldError("planner_config", "'" + c.planner_config + "' is not a readable file");
  if (!c.models.seed_file.empty() && !fs::is_regular_file(c.models.seed_file))
    throw FieldError("models.seed_file", "'" + c.models.seed_file + "' is not a readable file");
  return c;
}

ServiceConfig loadServiceConfigFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw FieldError("config", "cannot open '" + path + "'");
  json j;
  try {
    std::stringstream text;
    text << in.rdbuf();
    j = json_read::parseStrict(text.str());  // FieldError naming a duplicate key
  } catch (const json::parse_error& e) {
    throw FieldError("config", "'" + path + "' is not valid JSON: " + e.what());
  }
  return serviceConfigFromJson(j, fs::absolute(path).parent_path().string());
}

}  // namespace drcmpc::service
