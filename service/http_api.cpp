// Eigen before httplib.h: httplib pulls <resolv.h>, whose _res macro breaks Eigen.
#include <Eigen/Dense>
#include "service/gated_http_server.h"  // httplib.h

#include <algorithm>
#include <cctype>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>

#include "core/planner/planner.h"
#include "io/json_field_error.h"
#include "io/plan_json.h"
#include "service/api_error.h"
#include "service/api_routes.h"
#include "service/http_api.h"
#include "service/json_limits.h"
#include "service/openapi_document.h"
#include "service/predict_request.h"
#include "service/response_capture.h"
#include "service/static_files.h"
#include "wire/client_id.h"

namespace drcmpc::service {
namespace {

using nlohmann::json;
using Handler = std::function<void(const httplib::Request&, httplib::Response&)>;

constexpr std::size_t kMaxLogPage = 1000;

// Bodies go out uncompressed (the pre-routing handler below drops Accept-Encoding). httplib
// compresses a body for any client that accepts it, and browsers always accept Brotli, which
// httplib runs at its slowest quality: 0.2 s for a 20 KB model file here, over a minute for the
// dashboard's 4.8 MB plotting library, and seconds for a page of /v1/log; on loopback compression
// gains nothing. (A content provider would also skip compression, but httplib abandons a
// provider's body once the server is stopping, so requests in flight at SIGTERM lost their
// answers: tests/service/service_shutdown_test.cpp.)
void setBody(httplib::Response& res, std::string body, const char* content_type) {
  res.set_content(std::move(body), content_type);
}

void sendJson(httplib::Response& res, int status, const json& body) {
  res.status = status;
  setBody(res, body.dump(-1, ' ', false, json::error_handler_t::replace), "application/json");
}

void sendError(httplib::Response& res, const ApiError& e) {
  sendJson(res, e.status(), e.body());
  if (e.status() == 401) res.set_header("WWW-Authenticate", "Bearer");
  if (e.status() == 503) res.set_header("Retry-After", "1");
}

// Constant-time comparison: the time a wrong token takes must not tell how much of it matched.
bool sameToken(const std::string& a, const std::string& b) {
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (std::size_t k = 0; k < a.size(); ++k)
    diff |= static_cast<unsigned char>(a[k] ^ (k < b.size() ? b[k] : 0));
  return diff == 0;
}

json jobJson(const JobInfo& j) {
  auto orNull = [](const std::string& s) { return s.empty() ? json(nullptr) : json(s); };
  return {{"id", j.id},
          {"kind", j.kind},
          {"model", j.model},
          {"state", toString(j.state)},
          {"progress", j.progress},
          {"stage", j.stage},
          {"error", orNull(j.error)},
          {"version", j.version ? json(*j.version) : json(nullptr)},
          {"created", j.created},
          {"started", orNull(j.started)},
          {"finished", orNull(j.finished)}};
}

// A query parameter as a whole number in [lo, hi], or fallback when absent.
std::uint64_t queryNumber(const httplib::Request& req, const char* key, std::uint64_t fallback,
                          std::uint64_t lo, std::uint64_t hi) {
  if (!req.has_param(key)) return fallback;
  const std::string v = req.get_param_value(key);
  if (v.empty() || v.size() > 19 || v.find_first_not_of("0123456789") != std::string::npos ||
      std::stoull(v) < lo || std::stoull(v) > hi)
    throw ApiError(400, "invalid_request",
                   std::string(key) + ": must be a whole number in [" + std::to_string(lo) + ", " +
                       std::to_string(hi) + "], got '" + v + "'",
                   key);
  return std::stoull(v);
}

std::string modelNameParam(const httplib::Request& req) {
  const std::string name = req.matches[1];
  try {
    ModelStore::validateName(name);
  } catch (const StoreError& e) {
    throw ApiError(400, "invalid_request", std::string("name: ") + e.what(), "name");
  }
  return name;
}

HttpLimits limitsOf(const HttpConfig& h) {
  HttpLimits l;
  l.request_timeout_ms = h.request_timeout_ms;
  l.idle_timeout_ms = h.idle_timeout_ms;
  l.max_connections = h.max_connections;
  l.max_connections_per_peer = h.max_connections_per_peer;
  l.max_header_bytes = h.max_header_bytes;
  l.body_limit_bytes = h.body_limit_bytes;
  l.replace_at_peer_cap = h.at_peer_cap == "replace_oldest_waiting";
  l.send_timeout_ms = h.send_timeout_ms;
  l.max_buffered_response_bytes = h.max_buffered_response_bytes;
  l.shutdown_grace_ms = h.shutdown_grace_ms;
  return l;
}

// A refusal of the connection gate, as a complete response in the one error format.
std::string gateRefusalResponse(int status, const std::string& body) {
  const char* reason = status == 400   ? "Bad Request"
                       : status == 408 ? "Request Timeout"
                       : status == 413 ? "Payload Too Large"
                       : status == 431 ? "Request Header Fields Too Large"
                                       : "Service Unavailable";
  return "HTTP/1.1 " + std::to_string(status) + " " + reason +
         "\r\nContent-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) +
         "\r\nConnection: close\r\n" + (status == 503 ? "Retry-After: 1\r\n" : "") + "\r\n" + body;
}

// The method and path of a request line ("GET /v1/log?after=3 HTTP/1.1"), as far as it arrived.
std::pair<std::string, std::string> methodAndPath(const std::string& line) {
  const std::size_t sp = line.find(' ');
  if (sp == std::string::npos) return {line.substr(0, line.find('\r')), ""};
  const std::size_t end = line.find_first_of(" ?\r", sp + 1);
  return {line.substr(0, sp), line.substr(sp + 1, end == std::string::npos ? end : end - sp - 1)};
}

}  // namespace

struct HttpApi::Impl {
  ServiceContext& ctx;
  ResponseCapture capture;
  // GET /v1/openapi.json: written once, with this service's limits (service/openapi_document.h).
  const std::string openapi_text;
  GatedServer server;
  int port = 0;

  explicit Impl(ServiceContext& c)
      : ctx(c),
        capture(c.config.http.capture_file),
        openapi_text(openApiDocument(c.planner_config, c.config.request_bounds).dump(2)),
        server(limitsOf(c.config.http), c.config.http.threads,
               [this](int status, const std::string& code, const std::string& message,
                      const std::string& field, const std::string& request_line) {
                 return gateRefusal(status, code, message, field, request_line);
               }) {}

  // A request the connection gate refused (408, 413, 431, 400, 503): counted and recorded like
  // every answered request, by the route its request line names.
  std::string gateRefusal(int status, const std::string& code, const std::string& message,
                          const std::string& field, const std::string& request_line) {
    const std::string body = ApiError(status, code, message, field)
                                 .body()
                                 .dump(-1, ' ', false, json::error_handler_t::replace);
    const auto [method, path] = methodAndPath(request_line);
    ctx.metrics.httpRequest(path.empty() ? "unmatched" : routeLabel(method, path), method, status);
    capture.record(method, path, status, "application/json", body);
    return gateRefusalResponse(status, body);
  }

  // Every handler runs inside this: exceptions become the one error format.
  Handler guarded(std::function<void(const httplib::Request&, httplib::Response&)> fn) {
    return [fn = std::move(fn)](const httplib::Request& req, httplib::Response& res) {
      try {
        fn(req, res);
      } catch (const ApiError& e) {
        sendError(res, e);
      } catch (const FieldError& e) {
        sendError(res, ApiError(400, "invalid_request", e.what(), e.field()));
      } catch (const StoreError& e) {
        const int status = e.kind() == StoreError::Kind::NotFound  ? 404
                           : e.kind() == StoreError::Kind::Invalid ? 400
                                                                   : 500;
        // A model that exists without the version asked for is unknown_version.
        const bool version = status == 404 && e.field() == "version";
        sendError(res, ApiError(status,
                                version         ? "unknown_version"
                                : status == 404 ? "unknown_model"
                                : status == 400 ? "invalid_request"
                                                : "store_error",
                                e.what(), e.field()));
      } catch (const std::exception& e) {
        sendError(res, ApiError(500, "internal", e.what()));
      }
    };
  }

  void requireToken(const httplib::Request& req) const {
    if (!ctx.config.http.token) return;
    const std::string auth = req.get_header_value("Authorization");
    if (auth.rfind("Bearer ", 0) != 0 || !sameToken(auth.substr(7), *ctx.config.http.token))
      throw ApiError(401, "unauthorized",
                     "this endpoint needs the header 'Authorization: Bearer <token>' with the "
                     "service's token",
                     "Authorization");
  }

  // A web page open in a local browser can send requests here. A form or a "simple" fetch can
  // only send text/plain, form or multipart bodies, and an application/json body from another
  // origin needs a CORS preflight this service never grants; so every POST must say
  // application/json (415), and one that a browser marks as coming from another origin (Origin
  // other than this service's own) is refused (403).
  static std::optional<ApiError> crossSiteRefusal(const httplib::Request& req) {
    std::string type = req.get_header_value("Content-Type");
    type = type.substr(0, type.find(';'));
    type.erase(std::remove_if(type.begin(), type.end(), [](unsigned char c) { return c == ' '; }),
               type.end());
    std::transform(type.begin(), type.end(), type.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (type != "application/json")
      return ApiError(415, "unsupported_media_type",
                      "Content-Type: POST bodies must be application/json", "Content-Type");
    if (req.has_header("Origin")) {
      const std::string origin = req.get_header_value("Origin");
      if (origin != "http://" + req.get_header_value("Host"))
        return ApiError(403, "cross_origin",
                        "Origin: requests from '" + origin.substr(0, 100) +
                            "' are refused (only the service's own pages may POST)",
                        "Origin");
    }
    return std::nullopt;
  }

  json body(const httplib::Request& req) const {
    const HttpConfig& h = ctx.config.http;
    return parseBodyObject(req.body, {h.max_json_depth, h.max_json_values, h.max_json_containers});
  }

  // --- routes -----------------------------------------------------------------------------

  void health(const httplib::Request&, httplib::Response& res) {
    const auto active = ctx.models.active(ctx.config.models.default_name);
    const double uptime =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - ctx.started).count();
    sendJson(res, 200,
             {{"status", "ok"},
              {"version", DRCMPC_VERSION},
              {"uptime_s", uptime},
              {"workers", ctx.pool.workers()},
              {"queue_depth", ctx.pool.depth()},
              {"queue_capacity", ctx.pool.capacity()},
              {"default_model",
               active ? json{{"name", active->name}, {"version", active->version}} : json(nullptr)},
              {"dds", ctx.config.dds.enabled},
              {"log_seq", ctx.log.lastSeq()},
              {"dashboard", dashboardFiles()}});
  }

  // The optional files of the dashboard that its page asks about here instead of probing for
  // them: a probe of a missing file is a 404 in the browser's console.
  json dashboardFiles() const {
    const std::string& dir = ctx.config.dashboard_dir;
    auto has = [&dir](const char* url_path) {
      return !dir.empty() && resolveStaticFile(dir, url_path).has_value();
    };
    return {{"plotting_library", has("/vendor/plotly-cartesian.min.js")},
            {"demo_study", has("/demo/study/summary.json")}};
  }

  void plan(const httplib::Request& req, httplib::Response& res) {
    json j = body(req);
    PlanCall call;
    call.source = Source::Http;
    if (auto m = j.find("model"); m != j.end() && !m->is_null()) {
      if (!m->is_string())
        throw ApiError(400, "invalid_request",
                       "model: must be a string, \"name\" or \"name@version\"", "model");
      call.model = wire::parseModelRef(m->get<std::string>());
    }
    call.client_id = "http:" + req.remote_addr;
    if (auto c = j.find("client_id"); c != j.end() && !c->is_null()) {
      if (!c->is_string()) throw FieldError("client_id", "must be a string");
      call.client_id = c->get<std::string>();
      wire::checkClientId(call.client_id);
    }
    call.request = planRequestFromJson(j);  // FieldError: 400 naming the field
    // Blocking: solved on this connection's thread, done runs before submit returns.
    PlanOutcome o;
    ctx.gateway.submit(std::move(call), [&o](PlanOutcome&& outcome) { o = std::move(outcome); });
    if (o.kind == PlanOutcome::Kind::Refused)
      throw ApiError(o.http_status, o.code, o.message, o.field);
    if (o.response.status == PlanStatus::Invalid)
      throw ApiError(400, "invalid_request", o.response.message, o.response.field);
    res.status = 200;
    setBody(res, o.response_json, "application/json");
  }

  void predictRoute(const httplib::Request& req, httplib::Response& res) {
    const PredictRequest p = predictRequestFromJson(body(req));
    validatePredictRequest(p, ctx.planner_config, ctx.config.request_bounds);
    std::shared_ptr<const ServedModel> model =
        p.model ? ctx.models.resolve(*p.model) : ctx.models.active(ctx.config.models.default_name);
    if (!model)
      throw ApiError(
          404, "unknown_model",
          "model: the default model '" + ctx.config.models.default_name + "' does not exist",
          "model");
    sendJson(res, 200, predict(model->fitted, p));
  }

  void models(const httplib::Request&, httplib::Response& res) {
    json list = json::array();
    for (const std::string& name : ctx.store.names()) {
      const auto versions = ctx.store.versions(name);
      list.push_back({{"name", name},
                      {"active_version", ctx.store.activeVersion(name)},
                      {"versions", versions.size()},
                      {"default", name == ctx.config.models.default_name}});
    }
    sendJson(res, 200, {{"default", ctx.config.models.default_name}, {"models", list}});
  }

  void model(const httplib::Request& req, httplib::Response& res) {
    const std::string name = modelNameParam(req);
    std::optional<int> version;
    if (req.has_param("version"))
      version = static_cast<int>(queryNumber(req, "version", 0, 1, 999999));
    if (!ctx.store.has(name))
      throw ApiError(404, "unknown_model", "name: no model '" + name + "'", "name");
    res.status = 200;
    setBody(res, ctx.store.readModelText(name, version), "application/json");
  }

  void versions(const httplib::Request& req, httplib::Response& res) {
    const std::string name = modelNameParam(req);
    if (!ctx.store.has(name))
      throw ApiError(404, "unknown_model", "name: no model '" + name + "'", "name");
    json list = json::array();
    for (const ModelVersion& v : ctx.store.versions(name))
      list.push_back({{"version", v.version}, {"active", v.active}, {"size_bytes", v.size_bytes}});
    sendJson(
        res, 200,
        {{"name", name}, {"active_version", ctx.store.activeVersion(name)}, {"versions", list}});
  }

  void activate(const httplib::Request& req, httplib::Response& res) {
    requireToken(req);
    const std::string name = modelNameParam(req);
    const json j = body(req);
    for (auto it = j.begin(); it != j.end(); ++it)
      if (it.key() != "version") throw FieldError(it.key(), "is not a known field (only version)");
    auto v = j.find("version");
    if (v == j.end()) throw FieldError("version", "is missing");
    if (!v->is_number_integer() || v->get<long long>() < 1 || v->get<long long>() > 999999)
      throw FieldError("version", "must be a whole number >= 1");
    if (!ctx.store.has(name))
      throw ApiError(404, "unknown_model", "name: no model '" + name + "'", "name");
    const int version = static_cast<int>(v->get<long long>());
    int previous = 0;
    try {
      previous = ctx.models.activate(name, version);
    } catch (const StoreError& e) {
      if (e.kind() == StoreError::Kind::NotFound)
        throw ApiError(404, "unknown_version", e.what(), "version");
      throw;
    }
    sendJson(res, 200, {{"name", name}, {"version", version}, {"previous_version", previous}});
  }

  void train(const httplib::Request& req, httplib::Response& res) {
    requireToken(req);
    const json j = body(req);
    for (auto it = j.begin(); it != j.end(); ++it)
      if (it.key() != "model" && it.key() != "config" && it.key() != "records")
        throw FieldError(it.key(), "is not a known field (model, config, records)");
    std::string name = ctx.config.models.default_name;
    if (auto m = j.find("model"); m != j.end()) {
      if (!m->is_string()) throw FieldError("model", "must be a model name");
      name = m->get<std::string>();
      try {
        ModelStore::validateName(name);
      } catch (const StoreError& e) {
        throw FieldError("model", e.what());
      }
    }
    const bool has_config = j.contains("config"), has_records = j.contains("records");
    if (has_config == has_records)
      throw FieldError(has_config ? "records" : "config",
                       "give exactly one of config (a training configuration) and records "
                       "(episode-log records)");
    JobWork work;
    std::string kind;
    TrainingBackend& training = ctx.training;
    if (has_config) {
      const json config = j["config"];
      if (!config.is_object())
        throw FieldError("config", "must be a training configuration object");
      training.checkConfig(config);
      kind = "train";
      work = [&training, name, config](const JobProgress& progress) {
        return training.trainAndPublish(name, config, progress);
      };
    } else {
      if (!j["records"].is_array()) throw FieldError("records", "must be an array of records");
      std::vector<json> records(j["records"].begin(), j["records"].end());
      for (std::size_t k = 0; k < records.size(); ++k)
        if (!records[k].is_object())
          throw FieldError("records[" + std::to_string(k) + "]", "must be an object");
      if (!ctx.store.has(name))
        throw ApiError(404, "unknown_model", "model: no model '" + name + "' to update", "model");
      training.checkRecords(records);
      kind = "update";
      work = [&training, name, records = std::move(records)](const JobProgress& progress) {
        return training.updateModelWithEpisodes(name, records, progress);
      };
    }
    JobInfo job;
    try {
      job = ctx.jobs.submit(kind, name, std::move(work));
    } catch (const JobQueueFull& e) {
      throw ApiError(503, "busy", e.what(), "");
    } catch (const std::runtime_error& e) {
      throw ApiError(503, "shutting_down", e.what());
    }
    res.set_header("Location", "/v1/jobs/" + job.id);
    sendJson(res, 202, {{"job", jobJson(job)}});
  }

  void job(const httplib::Request& req, httplib::Response& res) {
    const std::string id = req.matches[1];
    const auto j = ctx.jobs.get(id);
    if (!j) throw ApiError(404, "unknown_job", "id: no job '" + id + "'", "id");
    sendJson(res, 200, {{"job", jobJson(*j)}});
  }

  void logRoute(const httplib::Request& req, httplib::Response& res) {
    const std::uint64_t after = queryNumber(req, "after", 0, 0, ~0ull >> 1);
    const std::size_t limit = queryNumber(req, "limit", 100, 1, kMaxLogPage);
    LogPage page = ctx.log.read(after, limit);
    // A page stops at about log.max_page_bytes (at least one record): a thousand records of
    // megabytes each (lines written before strings were capped) would be gigabytes. The gate
    // reads a connection's next request only once this page is out (service/
    // http_connection_gate.h), so a client holds one page at a time, however it pipelines.
    const std::size_t max_bytes = ctx.config.log.max_page_bytes;
    std::size_t bytes = 0, kept = 0;
    for (; kept < page.records.size(); ++kept) {
      bytes += page.records[kept].dump(-1, ' ', false, json::error_handler_t::replace).size();
      if (kept > 0 && bytes > max_bytes) break;
    }
    page.records.resize(kept);
    json problems = json::array();
    for (const auto& p : page.problems)
      problems.push_back({{"file", p.file}, {"offset", p.offset}, {"reason", p.reason}});
    const std::uint64_t next =
        page.records.empty() ? after : page.records.back()["seq"].get<std::uint64_t>();
    json out = {{"records", page.records},
                {"problems", problems},
                {"last_seq", page.last_seq},
                {"next_after", next}};
    sendJson(res, 200, out);
  }

  void openapi(const httplib::Request&, httplib::Response& res) {
    res.status = 200;
    setBody(res, openapi_text, "application/json");
  }

  void metrics(const httplib::Request&, httplib::Response& res) {
    MetricsSnapshot g;
    g.queue_depth = ctx.pool.depth();
    g.queue_capacity = ctx.pool.capacity();
    g.workers = ctx.pool.workers();
    g.active_versions = ctx.models.activeVersions();
    g.log_seq = ctx.log.lastSeq();
    g.jobs_by_state = ctx.jobs.countByState();
    g.worker_restarts = ctx.pool.restarts();
    g.http_connections = server.openConnections();
    g.http_connections_sending = server.connectionsSending();
    res.status = 200;
    setBody(res, ctx.metrics.render(g), "text/plain; version=0.0.4; charset=utf-8");
  }

  void staticFile(const httplib::Request& req, httplib::Response& res) {
    const std::string& dir = ctx.config.dashboard_dir;
    const auto file = dir.empty() ? std::nullopt : resolveStaticFile(dir, req.path);
    if (!file) throw ApiError(404, "not_found", "no route or file " + req.path, "path");
    std::ifstream in(*file, std::ios::binary);
    std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    res.status = 200;
    setBody(res, std::move(content), contentTypeFor(*file));
  }

  // A path with no route for this method: 405 if another method has one, else 404.
  void noRoute(const httplib::Request& req, httplib::Response& res) {
    const auto methods = methodsForPath(req.path);
    if (methods.empty())
      throw ApiError(404, "not_found", "no route " + req.method + " " + req.path, "path");
    std::string allow;
    for (const auto& m : methods) allow += (allow.empty() ? "" : ", ") + m;
    res.set_header("Allow", allow);
    throw ApiError(405, "method_not_allowed",
                   req.method + " is not allowed on " + req.path + " (allowed: " + allow + ")",
                   "method");
  }

  // --- wiring -----------------------------------------------------------------------------

  void registerRoutes() {
    using Member = void (Impl::*)(const httplib::Request&, httplib::Response&);
    const std::map<std::pair<std::string, std::string>, Member> handlers = {
        {{"GET", "/v1/health"}, &Impl::health},
        {{"POST", "/v1/plan"}, &Impl::plan},
        {{"POST", "/v1/predict"}, &Impl::predictRoute},
        {{"GET", "/v1/models"}, &Impl::models},
        {{"GET", "/v1/models/{name}"}, &Impl::model},
        {{"GET", "/v1/models/{name}/versions"}, &Impl::versions},
        {{"POST", "/v1/models/{name}/activate"}, &Impl::activate},
        {{"POST", "/v1/train"}, &Impl::train},
        {{"GET", "/v1/jobs/{id}"}, &Impl::job},
        {{"GET", "/v1/log"}, &Impl::logRoute},
        {{"GET", "/v1/openapi.json"}, &Impl::openapi},
        {{"GET", "/metrics"}, &Impl::metrics},
        {{"GET", "/"}, &Impl::staticFile},
    };
    // The route table and the handlers must agree exactly: a route without a handler, or a
    // handler without a documented route, stops the service at start.
    if (handlers.size() != std::size(kApiRoutes))
      throw std::logic_error("http: handlers and kApiRoutes differ in number");
    for (const ApiRoute& r : kApiRoutes) {
      auto it = handlers.find({r.method, r.path});
      if (it == handlers.end())
        throw std::logic_error(std::string("http: no handler for ") + r.method + " " + r.path);
      Handler h = guarded([this, m = it->second](const httplib::Request& q, httplib::Response& s) {
        (this->*m)(q, s);
      });
      const std::string pattern = templateRegex(r.path);
      if (std::strcmp(r.method, "GET") == 0)
        server.Get(pattern, h);
      else
        server.Post(pattern, h);
    }
    // Fallbacks, registered last: dashboard files for other GETs, then 405/404.
    server.Get(".*", guarded([this](const httplib::Request& q, httplib::Response& s) {
                 if (q.path.rfind("/v1/", 0) == 0 || q.path == "/metrics") return noRoute(q, s);
                 if (!methodsForPath(q.path).empty()) return noRoute(q, s);
                 staticFile(q, s);
               }));
    Handler none =
        guarded([this](const httplib::Request& q, httplib::Response& s) { noRoute(q, s); });
    server.Post(".*", none);
    server.Put(".*", none);
    server.Patch(".*", none);
    server.Delete(".*", none);
    server.Options(".*", none);
  }

  void configure() {
    const HttpConfig& h = ctx.config.http;
    server.set_tcp_nodelay(true);  // else keep-alive clients wait ~40 ms (Nagle + delayed ACK)
    server.set_keep_alive_max_count(static_cast<std::size_t>(h.keep_alive_max_count));
    // Only what the Keep-Alive header announces: the gate closes idle connections itself.
    server.set_keep_alive_timeout(std::max(1, h.idle_timeout_ms / 1000));
    server.set_payload_max_length(h.body_limit_bytes);
    server.set_read_timeout(10, 0);
    server.set_write_timeout(10, 0);
    // Bodies must come with a Content-Length: httplib reads chunked bodies and bodies without a
    // length into memory without applying the payload limit.
    server.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
      // No compression (setBody above): httplib decides from the request's Accept-Encoding when
      // it writes the response, after routing. The request object is httplib's own, non-const.
      const_cast<httplib::Request&>(req).headers.erase("Accept-Encoding");
      const bool has_body_method =
          req.method == "POST" || req.method == "PUT" || req.method == "PATCH";
      // A method the path has no route for gets its 405 (or 404), body or not.
      const auto methods = methodsForPath(req.path);
      const bool routed = std::find(methods.begin(), methods.end(), req.method) != methods.end();
      if (req.has_header("Transfer-Encoding") ||
          (has_body_method && routed && !req.has_header("Content-Length"))) {
        sendError(res, ApiError(411, "length_required",
                                "request bodies need a Content-Length header (no chunked "
                                "transfer encoding)",
                                "Content-Length"));
        res.set_header("Connection", "close");
        return httplib::Server::HandlerResponse::Handled;
      }
      if (req.method == "POST" && routed) {
        if (auto refusal = crossSiteRefusal(req)) {
          sendError(res, *refusal);
          return httplib::Server::HandlerResponse::Handled;
        }
      }
      return httplib::Server::HandlerResponse::Unhandled;
    });
    // Responses httplib makes itself (413 over the body limit, 400 for an unparsable request
    // line, 404/405 fallbacks are ours) get the one error format too.
    server.set_error_handler([this](const httplib::Request& req, httplib::Response& res) {
      if (!res.body.empty()) return;
      if (res.status == 413) {
        sendError(res, ApiError(413, "payload_too_large",
                                "body: larger than the limit of " +
                                    std::to_string(ctx.config.http.body_limit_bytes) + " bytes",
                                "body"));
      } else if (res.status == 400 && !req.target.empty() && !req.version.empty() &&
                 req.method != "GET" && req.method != "POST" && req.method != "HEAD" &&
                 req.method != "PUT" && req.method != "DELETE" && req.method != "PATCH" &&
                 req.method != "OPTIONS") {
        sendError(res,
                  ApiError(405, "method_not_allowed", req.method + " is not supported", "method"));
        std::string allow;
        for (const auto& m : methodsForPath(req.target.substr(0, req.target.find('?'))))
          allow += (allow.empty() ? "" : ", ") + m;
        res.set_header("Allow", allow.empty() ? "GET, POST" : allow);
      } else {
        sendError(res, ApiError(res.status, res.status == 404 ? "not_found" : "bad_request",
                                "HTTP " + std::to_string(res.status) + " for " + req.method + " " +
                                    req.path));
      }
    });
    server.set_exception_handler(
        [](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
          std::string what = "unknown error";
          try {
            if (ep) std::rethrow_exception(ep);
          } catch (const std::exception& e) {
            what = e.what();
          } catch (...) {
          }
          sendError(res, ApiError(500, "internal", what));
        });
    server.set_logger([this](const httplib::Request& req, const httplib::Response& res) {
      ctx.metrics.httpRequest(routeLabel(req.method, req.path), req.method, res.status);
      capture.record(req.method, req.path, res.status, res.get_header_value("Content-Type"),
                     res.body);
    });
    registerRoutes();
  }
};

HttpApi::HttpApi(ServiceContext& ctx) : impl_(std::make_unique<Impl>(ctx)) { impl_->configure(); }

HttpApi::~HttpApi() = default;

int HttpApi::bind() {
  const HttpConfig& h = impl_->ctx.config.http;
  if (h.port == 0) {
    impl_->port = impl_->server.bind_to_any_port(h.host);
    if (impl_->port <= 0) throw std::runtime_error("http: cannot bind " + h.host + ":0");
  } else {
    if (!impl_->server.bind_to_port(h.host, h.port))
      throw std::runtime_error("http: cannot bind " + h.host + ":" + std::to_string(h.port) +
                               " (in use, or not an address of this machine)");
    impl_->port = h.port;
  }
  impl_->server.widenBacklog(h.max_connections);
  return impl_->port;
}

void HttpApi::run() {
  impl_->server.listen_after_bind();
  impl_->server.drain();
}

void HttpApi::stop() { impl_->server.stop(); }

}  // namespace drcmpc::service
