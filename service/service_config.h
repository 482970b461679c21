#pragma once
// The configuration of drcmpc-service (config/service.json), every field documented where it is
// declared, defaults in one place. serviceConfigFromJson validates everything at start and throws
// FieldError naming the field ("http.port: must be an integer in [0, 65535]"); unknown fields are
// rejected so that a typo never silently becomes a default. Relative paths are resolved against
// the folder of the configuration file, so the service behaves the same from any directory.
#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "core/planner/request_validation.h"
#include "io/json_field_error.h"

namespace drcmpc::service {

struct HttpConfig {
  std::string host = "127.0.0.1";  // loopback by default; anything else is an explicit choice
  int port = 8080;                 // 0: any free port (written to the ready file)
  // Threads answering requests. A connection holds one only while its request, already arrived
  // whole, is answered (service/http_connection_gate.h): slow or idle clients hold none.
  int threads = 16;
  // Connection limits (docs/service.md "Limits").
  int request_timeout_ms = 5000;           // a request's headers and body must arrive within this
  int idle_timeout_ms = 5000;              // a connection without a request in progress is closed
  int max_connections = 512;               // open connections in all
  int max_connections_per_peer = 32;       // open connections from one peer address
  std::size_t max_header_bytes = 16384;    // larger request headers get 431
  std::size_t body_limit_bytes = 1 << 20;  // larger bodies get 413
  int max_json_depth = 32;                 // deeper bodies get 400 before they are parsed
  // A body with more JSON values (scalars, arrays and objects), or more arrays and objects, gets
  // 400 too_large while it is parsed, before the rest is built: 1 MB of "[]," is 349,000 arrays.
  std::size_t max_json_values = 250000;
  std::size_t max_json_containers = 50000;
  // At max_connections_per_peer: "replace_oldest_waiting" closes the peer's connection that has
  // waited longest without a complete request (idle ones first) to admit the new one, so that
  // one local user holding idle connections cannot lock out the others (all are 127.0.0.1);
  // "refuse" answers the new connection 503.
  std::string at_peer_cap = "replace_oldest_waiting";
  // A response the client does not read within this is abandoned (the connection closed).
  int send_timeout_ms = 10000;
  // Responses waiting for their clients to read them, in all; past this a request thread
  // writes its response itself (within send_timeout_ms).
  std::size_t max_buffered_response_bytes = 64u << 20;
  // After SIGTERM: requests arriving within this on open connections get 503 shutting_down.
  int shutdown_grace_ms = 500;
  // If set, POST /v1/train and POST /v1/models/{name}/activate need "Authorization: Bearer T".
  std::optional<std::string> token;
  int keep_alive_max_count = 100000;  // requests per keep-alive connection (httplib default 5)
  // If set, every response is appended there as a JSON line (service/response_capture.h).
  std::string capture_file;
};

struct DdsConfig {
  bool enabled = true;
  int domain = 0;  // [0, 232]: the ports of higher domains overflow
  // Participant profile, loaded before the default QoS is taken (never the built-in default).
  std::string profile = "dds/loopback.xml";
};

struct ModelsConfig {
  std::string store = "../models";       // ModelStore root
  std::string default_name = "default";  // the model of requests that name none
  // When the store has no default model at start: publish this model file as its first version,
  // or, when empty, the fixture model (trainer/fixture_model.h).
  std::string seed_file;
  bool create_default = true;  // false: a missing default model is a start-up error
};

struct LogConfig {
  std::string dir = "../logs";
  std::size_t rotate_bytes = 16u << 20;  // start a new file once the current one reaches this
  // A GET /v1/log page stops at about this many bytes of records (at least one record).
  std::size_t max_page_bytes = 1u << 20;
};

struct ServiceConfig {
  HttpConfig http;
  DdsConfig dds;
  ModelsConfig models;
  LogConfig log;
  // Physical bounds on the numbers of plan and predict requests ("request_bounds"), each at
  // most the planner's own (core/planner/request_validation.h).
  RequestBounds request_bounds;
  int workers = 0;          // planner threads; 0: the number of cores
  int queue_capacity = 64;  // waiting plan requests; beyond that: 503 / DDS "busy"
  std::string planner_config = "planner.json";  // "" : the built-in planner defaults
  std::string dashboard_dir = "../dashboard";   // static files under "/"; "" : none
  int max_jobs_kept = 100;                      // finished training jobs remembered
  int max_jobs_waiting = 4;  // training jobs queued or running; beyond that: 503 busy
  // Scenario paths in posted training configurations are relative to this folder, so that
  // config/train/*.json can be posted as they are.
  std::string training_base_dir = "train";
  // The folder every scenario file a posted training configuration names must lie in (after
  // resolving ".." and symbolic links); "." is the configuration file's folder, which holds
  // train/ and scenarios/.
  std::string training_files_dir = ".";

  // Worker count after resolving 0 to the number of cores.
  int effectiveWorkers() const;
};

// base_dir: the folder relative paths are taken from (the configuration file's).
ServiceConfig serviceConfigFromJson(const nlohmann::json& j, const std::string& base_dir);
ServiceConfig loadServiceConfigFile(const std::string& path);

}  // namespace drcmpc::service
