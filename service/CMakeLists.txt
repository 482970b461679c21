# drcmpc-service: the edges (HTTP via cpp-httplib, DDS via Fast DDS) around the core planners.
# The core library never sees any of this.

# The model store comes from branch `store` (io/model_store.{h,cpp} in drcmpc_io). Until it is
# merged, a stand-in with the same API is compiled from service/interim/.
if(EXISTS ${PROJECT_SOURCE_DIR}/io/model_store.cpp)
  add_library(drcmpc_model_store INTERFACE)
  target_link_libraries(drcmpc_model_store INTERFACE drcmpc_io)
else()
  add_library(drcmpc_model_store interim/io/model_store.cpp)
  target_include_directories(drcmpc_model_store PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/interim)
  target_link_libraries(drcmpc_model_store PUBLIC drcmpc_io)
endif()

# DDS participant and type conversions, shared by the service and its clients.
add_library(drcmpc_dds dds_participant.cpp dds_convert.cpp)
target_include_directories(drcmpc_dds PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drcmpc_dds PUBLIC drcmpc_dds_types drcmpc_io)

add_library(drcmpc_service
  service_config.cpp
  iso_time.cpp
  json_limits.cpp
  model_ref.cpp
  model_registry.cpp
  worker_protocol.cpp
  worker_process.cpp
  planner_worker.cpp
  worker_pool.cpp
  response_log.cpp
  metrics.cpp
  job_manager.cpp
  training_backend.cpp
  static_files.cpp
  api_routes.cpp
  predict_request.cpp
  plan_gateway.cpp
  http_api.cpp
  dds_bridge.cpp
  service.cpp
)
target_include_directories(drcmpc_service PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drcmpc_service
  PUBLIC drcmpc_core drcmpc_io drcmpc_trainer drcmpc_model_store drcmpc_dds
         nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE PkgConfig::HTTPLIB)

add_executable(drcmpc-service main.cpp)
target_link_libraries(drcmpc-service PRIVATE drcmpc_service)
