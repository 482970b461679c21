# drcmpc-service: the edges (HTTP via cpp-httplib, DDS via Fast DDS) around the core planners.
# The core library never sees any of this.

# The OpenAPI document is compiled in (GET /v1/openapi.json serves it without reading the tree).
set(openapi_text ${CMAKE_CURRENT_BINARY_DIR}/openapi_text.cpp)
add_custom_command(
  OUTPUT ${openapi_text}
  COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/openapi.json -DOUT=${openapi_text}
          -DNAME=kOpenApiTemplate -DNAMESPACE=drcmpc::service
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/openapi.json ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  COMMENT "Embedding service/openapi.json"
  VERBATIM)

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
  openapi_document.cpp
  ${openapi_text}
  response_capture.cpp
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
