# drcmpc-service: the edges (HTTP via cpp-httplib, DDS via Fast DDS) around the core planners.
# The core library never sees any of this.

# The DDS participant, conversions and client rules it shares with its clients are wire/.
add_library(drcmpc_service
  service_config.cpp
  iso_time.cpp
  json_limits.cpp
  model_registry.cpp
  worker_protocol.cpp
  worker_process.cpp
  planner_worker.cpp
  worker_pool.cpp
  response_log.cpp
  metrics.cpp
  job_manager.cpp
  training_worker.cpp
  training_backend.cpp
  static_files.cpp
  api_routes.cpp
  predict_request.cpp
  plan_gateway.cpp
  http_connection_gate.cpp
  gated_http_server.cpp
  http_api.cpp
  dds_bridge.cpp
  service.cpp
  token_file.cpp
)
target_include_directories(drcmpc_service PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drcmpc_service
  PUBLIC drcmpc_core drcmpc_io drcmpc_trainer drcmpc_wire
         nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE PkgConfig::HTTPLIB)

add_executable(drcmpc-service main.cpp)
target_link_libraries(drcmpc-service PRIVATE drcmpc_service)
drcmpc_use_ipopt_tuning(drcmpc-service)  # its planner worker processes are this binary too
