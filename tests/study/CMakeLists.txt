# The study: MMD estimator, configuration, seeds and shards, claims (library tests), and the
# drcmpc study / merge / report commands end to end (they run the built binary as a child).
function(drcmpc_study_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE drcmpc_study GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                                             ${PROJECT_SOURCE_DIR}/tests/unit)
  target_compile_definitions(${name} PRIVATE DRCMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             DRCMPC_BIN="$<TARGET_FILE:drcmpc>")
  add_dependencies(${name} drcmpc)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

drcmpc_study_test(study_mmd_test)
drcmpc_study_test(study_config_test)
drcmpc_study_test(study_claims_test)
drcmpc_study_test(study_cli_test)
