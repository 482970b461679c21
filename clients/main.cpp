// drcmpc-client: the command-line client of drcmpc-service (HTTP and DDS).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "clients/client_args.h"
#include "clients/dds_plan_client.h"
#include "clients/drive.h"
#include "clients/http_client.h"
#include "io/json_field_error.h"
#include "io/json_read.h"
#include "io/plan_json.h"
#include "io/wire_json.h"
#include "wire/dds_convert.h"

using namespace drcmpc;
using namespace drcmpc::clients;
using nlohmann::json;

namespace {

const char* kHelp = R"(drcmpc-client - client of drcmpc-service

Usage:
  drcmpc-client plan (--http URL | --dds [--domain D] [--profile XML]) [--model M]
                [--timeout-ms T] REQUEST.json
      Send one plan request (docs/api.md; "-" reads stdin) and print the response as JSON.
      --model: "name" or "name@version" (overrides the request's "model").
  drcmpc-client models --http URL list
  drcmpc-client models --http URL show NAME [--version V]
  drcmpc-client models --http URL versions NAME
  drcmpc-client models --http URL activate NAME VERSION [--token T]
  drcmpc-client train --http URL [--model NAME] (--config CONFIG.json | --records LOG.jsonl)
                [--wait] [--token T]
      Start a training job (a training configuration, or episode-log records) and print it;
      --wait polls GET /v1/jobs/{id} until it finishes.
  drcmpc-client job --http URL ID
  drcmpc-client drive --scenario FILE --via http|dds --out FILE.jsonl
                [--http URL] [--domain D] [--profile XML] [--client-id ID] [--timeout-ms T]
                [--planner nmpc|cmpc|drcmpc] [--epsilon E|model] [--model M]
                [--behavior neutral|cooperative|adversarial|constant_velocity]
                [--seed S] [--steps K] [--config PLANNER.json]
      One closed-loop episode of a scenario (config/scenarios/) as drcmpc simulate runs it,
      the ego's plan of every step requested from the service (--http defaults to
      http://127.0.0.1:8080, --domain to 0); the obstacles move locally. Writes the episode
      log (docs/episode-log.md) at the end and prints the summary. --config: the local world's
      planner configuration (the obstacles' MPCs); docs/service.md.

The token may also come from the environment: DRCMPC_TOKEN. The DDS profile defaults to
$DRCMPC_DDS_PROFILE, else ./config/dds/loopback.xml, else the source tree's.
Exit status: 0 success (plans: solved, solved_soft or fallback), 2 usage or invalid request
(HTTP 4xx), 3 the service did not answer, was busy, or failed (HTTP 5xx).
)";

std::string readFile(const std::string& path) {
  if (path == "-") {
    std::stringstream s;
    s << std::cin.rdbuf();
    return s.str();
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) usage("cannot open " + path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Prints an HTTP answer and maps its status to the exit status.
int show(const clients::HttpReply& r) {
  if (r.status == 0) {
    std::fprintf(stderr, "drcmpc-client: no answer: %s\n", r.error.c_str());
    return 3;
  }
  try {
    std::cout << json::parse(r.body).dump(2) << "\n";
  } catch (const json::exception&) {
    std::cout << r.body << (r.body.empty() || r.body.back() != '\n' ? "\n" : "");
  }
  return r.status < 400 ? 0 : r.status < 500 ? 2 : 3;
}

std::string token(const Args& a) {
  if (a.has("--token")) return a.get("--token");
  const char* env = std::getenv("DRCMPC_TOKEN");
  return env ? env : "";
}

int cmdPlan(const Args& a) {
  if (a.positional.size() != 1) usage("plan needs exactly one REQUEST.json");
  if (a.has("--http") == a.flag("--dds")) usage("plan needs exactly one of --http URL and --dds");
  const std::string text = readFile(a.positional[0]);
  const int timeout_ms = static_cast<int>(countOption(a, "--timeout-ms", 30000, 999999999));
  if (a.has("--http")) {
    std::string body = text;
    if (a.has("--model")) {
      json j;
      try {
        j = json_read::parseStrict(text);
      } catch (const json::exception& e) {
        usage(a.positional[0] + " is not valid JSON: " + e.what());
      } catch (const FieldError& e) {
        usage(a.positional[0] + ": " + e.what());
      }
      j["model"] = a.get("--model");
      body = j.dump();
    }
    clients::HttpClient http(a.get("--http"));
    return show(http.post("/v1/plan", body));
  }
  WireRequest wire;
  try {
    wire = wireRequestFromJson(json_read::parseStrict(text));
  } catch (const json::exception& e) {
    usage(a.positional[0] + " is not valid JSON: " + e.what());
  } catch (const FieldError& e) {
    std::fprintf(stderr, "drcmpc-client: %s\n", e.what());
    return 2;
  }
  if (a.has("--model")) wire.model = a.get("--model");
  const int domain = static_cast<int>(countOption(a, "--domain", 0, 999999999));
  std::unique_ptr<clients::DdsPlanClient> dds_client;
  try {
    dds_client = std::make_unique<clients::DdsPlanClient>(domain, ddsProfile(a), wire.client_id);
  } catch (const std::invalid_argument& e) {
    // A bad client_id is the request's fault, refused here before anything is sent: status 2
    // like any invalid request (3 is for a service that does not answer).
    std::fprintf(stderr, "drcmpc-client: client_id: %s\n", e.what());
    return 2;
  }
  clients::DdsPlanClient& client = *dds_client;
  if (!client.waitForService(std::chrono::milliseconds(std::min(timeout_ms, 10000)))) {
    std::fprintf(stderr, "drcmpc-client: no drcmpc-service on DDS domain %d\n", domain);
    return 3;
  }
  const auto response =
      client.plan(wire.request, wire.model, std::chrono::milliseconds(timeout_ms));
  if (!response) {
    std::fprintf(stderr, "drcmpc-client: no response within %d ms\n", timeout_ms);
    return 3;
  }
  // A plan prints as the HTTP API answers it; "busy" and other refusals keep their status.
  const auto plan = drcmpc::dds::responseFromMsg(*response);
  const json out = plan ? toJson(*plan)
                        : statusResponseJson(response->request_id(), response->status(),
                                             response->message(), response->field());
  std::cout << out.dump(2) << "\n";
  const std::string& s = response->status();
  return s == "invalid" ? 2 : s == "busy" ? 3 : 0;
}

int cmdModels(const Args& a) {
  if (!a.has("--http")) usage("models needs --http URL");
  if (a.positional.empty()) usage("models needs list, show, versions or activate");
  clients::HttpClient http(a.get("--http"), token(a));
  const std::string& what = a.positional[0];
  if (what == "list" && a.positional.size() == 1) return show(http.get("/v1/models"));
  if (what == "show" && a.positional.size() == 2) {
    std::string path = "/v1/models/" + a.positional[1];
    if (a.has("--version"))
      path += "?version=" + std::to_string(intNumber(a, "--version", a.get("--version")));
    return show(http.get(path));
  }
  if (what == "versions" && a.positional.size() == 2)
    return show(http.get("/v1/models/" + a.positional[1] + "/versions"));
  if (what == "activate" && a.positional.size() == 3)
    return show(http.post("/v1/models/" + a.positional[1] + "/activate",
                          json{{"version", intNumber(a, "VERSION", a.positional[2])}}.dump()));
  usage("models: bad arguments");
}

int cmdTrain(const Args& a) {
  if (!a.has("--http")) usage("train needs --http URL");
  if (a.has("--config") == a.has("--records"))
    usage("train needs exactly one of --config CONFIG.json and --records LOG.jsonl");
  json body = json::object();
  if (a.has("--model")) body["model"] = a.get("--model");
  try {
    if (a.has("--config")) {
      // Strict like the service (a key given twice is refused here, not lost in transit).
      body["config"] = json_read::parseStrict(readFile(a.get("--config")));
    } else {
      json records = json::array();
      std::istringstream lines(readFile(a.get("--records")));
      std::string line;
      while (std::getline(lines, line))
        if (!line.empty()) records.push_back(json_read::parseStrict(line));
      body["records"] = records;
    }
  } catch (const json::exception& e) {
    usage(std::string("training input is not valid JSON: ") + e.what());
  } catch (const FieldError& e) {
    usage(std::string("training input: ") + e.what());
  }
  clients::HttpClient http(a.get("--http"), token(a));
  const clients::HttpReply started = http.post("/v1/train", body.dump());
  if (!a.flag("--wait") || started.status != 202) return show(started);
  const std::string id = json::parse(started.body)["job"]["id"];
  for (;;) {
    const clients::HttpReply r = http.get("/v1/jobs/" + id);
    if (r.status != 200) return show(r);
    const std::string state = json::parse(r.body)["job"]["state"];
    if (state == "succeeded" || state == "failed") {
      show(r);
      return state == "succeeded" ? 0 : 3;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
}

int cmdJob(const Args& a) {
  if (!a.has("--http") || a.positional.size() != 1) usage("job needs --http URL and an ID");
  clients::HttpClient http(a.get("--http"));
  return show(http.get("/v1/jobs/" + a.positional[0]));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h") {
    std::fputs(kHelp, argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  const std::string cmd = argv[1];
  try {
    if (cmd == "plan")
      return cmdPlan(parse(
          argc, argv, {"--http", "--domain", "--profile", "--model", "--timeout-ms"}, {"--dds"}));
    if (cmd == "models")
      return cmdModels(parse(argc, argv, {"--http", "--token", "--version"}, {}));
    if (cmd == "train")
      return cmdTrain(
          parse(argc, argv, {"--http", "--token", "--model", "--config", "--records"}, {"--wait"}));
    if (cmd == "job") return cmdJob(parse(argc, argv, {"--http"}, {}));
    if (cmd == "drive")
      return driveCommand(parse(argc, argv,
                                {"--scenario", "--via", "--http", "--domain", "--profile",
                                 "--client-id", "--timeout-ms", "--planner", "--epsilon", "--model",
                                 "--behavior", "--seed", "--steps", "--out", "--config"},
                                {}));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "drcmpc-client %s: %s\n", cmd.c_str(), e.what());
    return 3;
  }
  usage("unknown command '" + cmd + "'");
}
