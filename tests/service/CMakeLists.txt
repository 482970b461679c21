# Tests of drcmpc-service: each starts the real service process (tests/service/service_process.h)
# on a free loopback port with its own temporary store and log. ctest names start "service.".
add_library(drcmpc_service_harness service_process.cpp)
target_include_directories(drcmpc_service_harness PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(drcmpc_service_harness PUBLIC nlohmann_json::nlohmann_json)
target_compile_definitions(drcmpc_service_harness PRIVATE
  DRCMPC_SERVICE_BIN="$<TARGET_FILE:drcmpc-service>"
  DRCMPC_CLI_BIN="$<TARGET_FILE:drcmpc>"
  DRCMPC_CLIENT_BIN="$<TARGET_FILE:drcmpc-client>"
  DRCMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The binaries the harness starts must be built before any service test runs.
add_dependencies(drcmpc_service_harness drcmpc-service drcmpc drcmpc-client)

# The contract, enforced (docs/api.md): every service test's service records each response it
# sends to ${capture_dir} (one file per service process), and service.openapi_responses, which
# ctest runs after all of them (fixture service_traffic), checks every record against
# service/openapi.json with ajv. service.capture_reset empties the folder first, so that a run
# checks its own traffic only.
set(capture_dir ${CMAKE_CURRENT_BINARY_DIR}/http-capture)
add_test(NAME service.capture_reset COMMAND ${CMAKE_COMMAND} -E rm -rf ${capture_dir})
set_tests_properties(service.capture_reset PROPERTIES FIXTURES_SETUP service_capture_reset)

function(drcmpc_service_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE drcmpc_service drcmpc_clients drcmpc_service_harness
                                        GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE DRCMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             DRCMPC_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} TEST_PREFIX "service." DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 300
                                  ENVIRONMENT "DRCMPC_TEST_HTTP_CAPTURE_DIR=${capture_dir}"
                                  FIXTURES_REQUIRED service_capture_reset
                                  FIXTURES_SETUP service_traffic)
endfunction()

# The independent oracle on the service's answers (service_oracle.h): the tests that plan feasible
# situations hand it every solved answer.
add_library(drcmpc_service_oracle STATIC service_oracle.cpp)
target_link_libraries(drcmpc_service_oracle PUBLIC drcmpc_test_oracle drcmpc_io drcmpc_wire
                                                   drcmpc_service_harness GTest::gtest)

drcmpc_service_test(service_config_test)
drcmpc_service_test(service_log_test)
drcmpc_service_test(service_http_test)
target_link_libraries(service_http_test PRIVATE drcmpc_service_oracle)
drcmpc_service_test(service_bad_requests_test)
drcmpc_service_test(service_concurrency_test)
target_link_libraries(service_concurrency_test PRIVATE drcmpc_service_oracle)
drcmpc_service_test(service_training_test)
drcmpc_service_test(service_dds_test)
target_link_libraries(service_dds_test PRIVATE drcmpc_service_oracle)
drcmpc_service_test(service_shutdown_test)
target_link_libraries(service_shutdown_test PRIVATE drcmpc_service_oracle)
drcmpc_service_test(service_openapi_test)
drcmpc_service_test(service_drive_test)
# Its busy-service test puts a small httplib front between drcmpc-client drive and the service.
target_link_libraries(service_drive_test PRIVATE PkgConfig::HTTPLIB drcmpc_service_oracle)

# The bad-input corpus of the plan request (bad_input_corpus.h), over HTTP and over DDS.
drcmpc_service_test(service_bad_input_test)
target_sources(service_bad_input_test PRIVATE bad_input_corpus.cpp)
target_link_libraries(service_bad_input_test PRIVATE drcmpc_service_oracle)

# The wire library's rules on their own (no service process).
add_executable(wire_client_id_test wire_client_id_test.cpp)
target_link_libraries(wire_client_id_test PRIVATE drcmpc_wire GTest::gtest_main)
gtest_discover_tests(wire_client_id_test TEST_PREFIX "wire." DISCOVERY_TIMEOUT 60)
add_executable(wire_convert_test wire_convert_test.cpp)
target_link_libraries(wire_convert_test PRIVATE drcmpc_wire GTest::gtest_main)
gtest_discover_tests(wire_convert_test TEST_PREFIX "wire." DISCOVERY_TIMEOUT 60)

# Slow, silent and flooding clients; its raw sockets and a keep-alive httplib client.
drcmpc_service_test(service_hostile_test)
target_link_libraries(service_hostile_test PRIVATE PkgConfig::HTTPLIB)

# Every response recorded above, against the document: a declared status for its operation, its
# content type, its body against the schema (at least 1,000 responses over the service tests).
# Registered whether or not node is installed: without it the test fails, naming the tool.
find_program(NODE_EXECUTABLE node)
set(node ${NODE_EXECUTABLE})
if(NOT NODE_EXECUTABLE)
  set(node node)
endif()
add_test(NAME service.openapi_responses
         COMMAND ${node} ${CMAKE_CURRENT_SOURCE_DIR}/openapi_validate.cjs
                 --spec ${PROJECT_SOURCE_DIR}/service/openapi.json --captures ${capture_dir}
                 --min 1000)
set_tests_properties(service.openapi_responses PROPERTIES FIXTURES_REQUIRED service_traffic
                                                          TIMEOUT 300)
