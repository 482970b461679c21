#include "clients/drive.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <stdexcept>
#include <thread>

#include "clients/dds_plan_client.h"
#include "clients/http_client.h"
#include "core/sim/simulator.h"
#include "io/atomic_file.h"
#include "io/episode_log.h"
#include "io/json_field_error.h"
#include "io/plan_json.h"
#include "io/planner_config_json.h"
#include "io/scenario_json.h"
#include "wire/client_id.h"
#include "wire/dds_convert.h"
#include "wire/model_ref.h"

namespace drcmpc::clients {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Ends the drive with an exit status (driveCommand's): 2 the request, 3 the service.
class DriveError : public std::runtime_error {
 public:
  DriveError(int exit_status, const std::string& what)
      : std::runtime_error(what), exit_status_(exit_status) {}
  int exitStatus() const { return exit_status_; }

 private:
  int exit_status_;
};

// A busy service (queue full) is asked again after 0.1, 0.2, 0.4, 0.8 and 1.6 s (3.1 s in all),
// then the drive fails.
constexpr int kBusyRetries = 5;
constexpr std::chrono::milliseconds kFirstBackoff{100};

// The service seen from one client: one plan per call.
class ServiceLink {
 public:
  virtual ~ServiceLink() = default;
  // "http://127.0.0.1:8080" or "DDS domain 0": for messages.
  virtual std::string where() const = 0;
  // Throws DriveError when the service cannot be reached.
  virtual void connect() = 0;
  // One attempt: the plan, or nullopt when the service was busy. Throws DriveError otherwise.
  virtual std::optional<PlanResponse> tryPlan(const PlanRequest& request) = 0;
};

class HttpLink : public ServiceLink {
 public:
  HttpLink(std::string url, std::string client_id, std::string model,
           std::chrono::milliseconds timeout)
      : url_(std::move(url)),
        client_id_(std::move(client_id)),
        model_(std::move(model)),
        http_(url_) {
    http_.setReadTimeout(timeout);
  }

  std::string where() const override { return url_; }

  void connect() override {
    const HttpReply h = http_.get("/v1/health");
    if (h.status == 0)
      throw DriveError(
          3, "the service at " + url_ + " does not answer (HTTP client error: " + h.error + ")");
    if (h.status != 200)
      throw DriveError(3, "the service at " + url_ + " answered GET /v1/health with HTTP " +
                              std::to_string(h.status));
  }

  std::optional<PlanResponse> tryPlan(const PlanRequest& request) override {
    json body = toJson(request);
    body["client_id"] = client_id_;
    if (!model_.empty()) body["model"] = model_;
    const HttpReply r = http_.post("/v1/plan", body.dump());
    if (r.status == 0)
      throw DriveError(
          3, "no answer from the service at " + url_ + " (HTTP client error: " + r.error + ")");
    if (r.status == 200) {
      try {
        return planResponseFromJson(json::parse(r.body));
      } catch (const json::exception& e) {
        throw DriveError(3, "the service at " + url_ +
                                " answered with something not JSON: " + std::string(e.what()));
      } catch (const FieldError& e) {
        throw DriveError(3, "the service at " + url_ +
                                " answered with something not a plan: " + std::string(e.what()));
      }
    }
    // Every other answer is {"error": {"code", "message", "field"}} (docs/service.md).
    std::string code = "?", message = r.body;
    try {
      const json e = json::parse(r.body).at("error");
      code = e.value("code", "?");
      message = e.value("message", "");
    } catch (const json::exception&) {
    }
    if (r.status == 503 && code == "busy") return std::nullopt;
    throw DriveError(r.status < 500 ? 2 : 3,
                     "the service at " + url_ + " refused the request (HTTP " +
                         std::to_string(r.status) + " " + code + ": " + message + ")");
  }

 private:
  std::string url_, client_id_, model_;
  HttpClient http_;
};

class DdsLink : public ServiceLink {
 public:
  DdsLink(int domain, const std::string& profile, const std::string& client_id, std::string model,
          std::chrono::milliseconds timeout)
      : domain_(domain),
        model_(std::move(model)),
        timeout_(timeout),
        client_(domain, profile, client_id) {}

  std::string where() const override { return "DDS domain " + std::to_string(domain_); }

  void connect() override {
    const auto wait = std::min(timeout_, std::chrono::milliseconds(10000));
    if (!client_.waitForService(wait))
      throw DriveError(3, "no drcmpc-service on DDS domain " + std::to_string(domain_) +
                              " (waited " + std::to_string(wait.count()) + " ms)");
  }

  std::optional<PlanResponse> tryPlan(const PlanRequest& request) override {
    const auto m = client_.plan(request, model_, timeout_);
    if (!m)
      throw DriveError(3, "no response on DDS domain " + std::to_string(domain_) + " within " +
                              std::to_string(timeout_.count()) + " ms");
    if (m->status() == "busy") return std::nullopt;
    if (m->status() == "invalid")
      throw DriveError(2, "the service refused the request (invalid: " + m->message() + ")");
    auto r = dds::responseFromMsg(*m);
    if (!r)
      throw DriveError(3,
                       "the service answered with status '" + m->status() + "': " + m->message());
    return r;
  }

 private:
  int domain_;
  std::string model_;
  std::chrono::milliseconds timeout_;
  DdsPlanClient client_;
};

std::string makeClientId() {
  std::random_device rd;
  char buf[64];
  std::snprintf(buf, sizeof buf, "drive-%d-%08x", static_cast<int>(::getpid()), rd());
  return buf;
}

// NAME or NAME@VERSION as the service reads it (wire/model_ref.h), checked here so that a
// typo is an option error rather than a refusal at step 0.
void checkModelRef(const std::string& ref) {
  try {
    wire::parseModelRef(ref);
  } catch (const FieldError& e) {
    usage("--" + std::string(e.what()));
  }
}

}  // namespace

int driveCommand(const Args& a) {
  if (!a.positional.empty())
    usage("drive takes no positional arguments, got '" + a.positional[0] + "'");
  if (!a.has("--scenario")) usage("drive needs --scenario FILE (e.g. config/scenarios/*.json)");
  if (!a.has("--via")) usage("drive needs --via http or --via dds");
  if (!a.has("--out")) usage("drive needs --out FILE.jsonl");
  const std::string via = a.get("--via");
  if (via != "http" && via != "dds") usage("--via must be http or dds, got '" + via + "'");
  if (via == "dds" && a.has("--http")) usage("--http is for --via http, not --via dds");
  for (const char* o : {"--domain", "--profile"})
    if (via == "http" && a.has(o)) usage(std::string(o) + " is for --via dds, not --via http");
  const std::string url = a.get("--http", "http://127.0.0.1:8080");
  if (url.rfind("http://", 0) != 0 && url.rfind("https://", 0) != 0)
    usage("--http must be a URL like http://127.0.0.1:8080, got '" + url + "'");
  const int domain = static_cast<int>(countOption(a, "--domain", 0, 999999999));
  if (domain > 232) usage("--domain must be a DDS domain id in [0, 232], got " + a.get("--domain"));
  const std::string profile = ddsProfile(a);
  if (via == "dds" && !fs::is_regular_file(profile))
    usage("--profile: no such file '" + profile + "'");
  const int timeout_ms = static_cast<int>(countOption(a, "--timeout-ms", 30000, 999999999));
  if (timeout_ms < 1) usage("--timeout-ms must be >= 1");
  const std::string client_id = a.has("--client-id") ? a.get("--client-id") : makeClientId();
  if (!wire::isValidClientId(client_id))
    usage("--client-id must be " + std::string(wire::kClientIdRule) + ", got '" + client_id + "'");

  EgoPolicy ego;
  try {
    ego.planner = plannerKindFromName(a.get("--planner", "nmpc"));
  } catch (const std::invalid_argument& e) {
    usage(std::string("--planner: ") + e.what());
  }
  if (a.has("--epsilon")) {
    const std::string e = a.get("--epsilon");
    if (e == "model") {
      ego.epsilon_from_model = true;
    } else {
      char* end = nullptr;
      const double v = std::strtod(e.c_str(), &end);
      if (e.empty() || *end != '\0' || !std::isfinite(v) || v < 0.0)
        usage("--epsilon must be a number >= 0 or 'model', got '" + e + "'");
      ego.epsilon = v;
    }
  }
  const std::string model = a.get("--model");
  if (a.has("--model")) checkModelRef(model);

  SimulationOptions opt;
  opt.seed = countOption(a, "--seed", 1, 999999999999999999ull);
  if (a.has("--steps")) {
    opt.steps = static_cast<int>(countOption(a, "--steps", 0, 100000));
    if (*opt.steps < 1) usage("--steps must be >= 1");
  }
  if (a.has("--behavior")) {
    try {
      opt.behavior = obstacleBehaviorFromName(a.get("--behavior"));
    } catch (const std::invalid_argument& e) {
      usage(std::string("--behavior: ") + e.what());
    }
  }

  const std::string out = a.get("--out");
  const fs::path out_dir = fs::path(out).parent_path();
  if (fs::is_directory(out)) usage("--out: '" + out + "' is a directory");
  if (!out_dir.empty() && !fs::is_directory(out_dir))
    usage("--out: no directory '" + out_dir.string() + "' to write the log into");

  const std::string scenario_path = a.get("--scenario");
  if (!fs::is_regular_file(scenario_path))
    usage("--scenario: no such file '" + scenario_path + "'");
  Scenario base;
  try {
    base = loadScenarioFile(scenario_path);
  } catch (const std::exception& e) {
    usage("--scenario " + scenario_path + ": " + e.what());
  }
  // The local world: dynamics, bounds and the obstacles' MPCs, solved without a deadline as in
  // drcmpc simulate. The ego's planner configuration is the service's.
  PlannerConfig config;
  if (a.has("--config")) {
    try {
      config = loadPlannerConfigFile(a.get("--config"));
    } catch (const std::exception& e) {
      usage("--config " + a.get("--config") + ": " + e.what());
    }
  }
  // A scenario with randomised initial conditions is drawn from the seed (as drcmpc simulate).
  std::mt19937_64 rng(opt.seed);
  const Scenario s = base.randomize.empty() ? base : sampleScenario(base, rng);

  std::unique_ptr<ServiceLink> link;
  try {
    if (via == "http")
      link =
          std::make_unique<HttpLink>(url, client_id, model, std::chrono::milliseconds(timeout_ms));
    else
      link = std::make_unique<DdsLink>(domain, profile, client_id, model,
                                       std::chrono::milliseconds(timeout_ms));
    link->connect();
  } catch (const DriveError& e) {
    std::fprintf(stderr, "drcmpc-client drive: %s\n", e.what());
    return e.exitStatus();
  } catch (const std::exception& e) {  // the DDS participant could not be made
    std::fprintf(stderr, "drcmpc-client drive: %s\n", e.what());
    return 3;
  }
  std::printf("drive: %s via %s as client %s\n", s.name.c_str(), link->where().c_str(),
              client_id.c_str());
  std::fflush(stdout);

  int step = 0;
  ego.plan_source = [&](const PlanRequest& request) -> PlanResponse {
    const int k = step++;
    try {
      auto backoff = kFirstBackoff;
      std::chrono::milliseconds waited{0};
      for (int attempt = 0;; ++attempt) {
        if (std::optional<PlanResponse> r = link->tryPlan(request)) {
          if (r->request_id != request.request_id)
            throw DriveError(3, "the service answered request '" + r->request_id + "' to '" +
                                    request.request_id + "'");
          return std::move(*r);
        }
        if (attempt == kBusyRetries)
          throw DriveError(3, "the service at " + link->where() + " stayed busy (" +
                                  std::to_string(kBusyRetries + 1) + " tries over " +
                                  std::to_string(waited.count()) + " ms)");
        std::this_thread::sleep_for(backoff);
        waited += backoff;
        backoff *= 2;
      }
    } catch (const DriveError& e) {
      throw DriveError(e.exitStatus(), "step " + std::to_string(k) + ": " + e.what());
    }
  };

  Episode e;
  try {
    Simulator sim(offlineConfig(config), nullptr);
    e = sim.run(s, ego, opt);
  } catch (const DriveError& err) {
    std::fprintf(stderr, "drcmpc-client drive: %s; no log written\n", err.what());
    return err.exitStatus();
  } catch (const std::invalid_argument& err) {  // the scenario and the options disagree
    std::fprintf(stderr, "drcmpc-client drive: %s\n", err.what());
    return 2;
  }
  try {
    writeEpisodeLog(e, out);
  } catch (const AtomicWriteError& err) {
    std::fprintf(stderr, "drcmpc-client drive: --out: %s\n", err.what());
    return 2;
  }
  std::fputs(episodeSummaryText(e).c_str(), stdout);
  std::printf("log: %s\n", out.c_str());
  return 0;
}

}  // namespace drcmpc::clients
