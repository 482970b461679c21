# Clients of drcmpc-service: the libraries (HTTP and DDS) the command, tests and benchmarks share.
add_library(drcmpc_clients http_client.cpp dds_plan_client.cpp)
target_include_directories(drcmpc_clients PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drcmpc_clients PUBLIC drcmpc_dds PRIVATE PkgConfig::HTTPLIB Eigen3::Eigen)

add_executable(drcmpc-client main.cpp)
target_compile_definitions(drcmpc-client PRIVATE DRCMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(drcmpc-client PRIVATE drcmpc_clients)
