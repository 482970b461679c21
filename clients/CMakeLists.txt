# Clients of drcmpc-service: the libraries (HTTP and DDS) the command, tests and benchmarks share.
add_library(drcmpc_clients http_client.cpp dds_plan_client.cpp)
target_include_directories(drcmpc_clients PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drcmpc_clients PUBLIC drcmpc_wire PRIVATE PkgConfig::HTTPLIB Eigen3::Eigen)

# drive runs the simulator (drcmpc_core) and writes episode logs (drcmpc_io) around the service.
add_executable(drcmpc-client main.cpp client_args.cpp drive.cpp)
target_compile_definitions(drcmpc-client PRIVATE DRCMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(drcmpc-client PRIVATE drcmpc_clients drcmpc_core drcmpc_io)
