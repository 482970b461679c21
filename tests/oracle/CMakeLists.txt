# The independent oracle of plans (docs/testing.md): Eigen and the model file's reader only, no
# planner code. Tests link it and call checkSolvedPlan on every solved plan they make.
add_library(drcmpc_test_oracle STATIC oracle.cpp worst_case.cpp bicycle_oracle.cpp ckme_oracle.cpp
                                      reachable_oracle.cpp)
target_include_directories(drcmpc_test_oracle PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR})
target_link_libraries(drcmpc_test_oracle PUBLIC Eigen3::Eigen drcmpc_io)
target_compile_features(drcmpc_test_oracle PUBLIC cxx_std_17)

add_executable(oracle_test oracle_test.cpp)
target_link_libraries(oracle_test PRIVATE drcmpc_test_oracle drcmpc_core drcmpc_io drcmpc_trainer
                                          GTest::gtest_main)
target_include_directories(oracle_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit)
gtest_discover_tests(oracle_test DISCOVERY_TIMEOUT 60)

# The oracle on a plan written to files (oracle_check_main.cpp), for tests whose plans come from
# another process (tests/install/embed_test.sh, the container test). Built with the tests, not
# installed. oracle.check_cli: plans of the three planners by `drcmpc plan` pass it, a corrupted
# one fails it (exit 1), a missing file is bad input (exit 2).
add_executable(drcmpc-oracle-check oracle_check_main.cpp)
target_link_libraries(drcmpc-oracle-check PRIVATE drcmpc_test_oracle drcmpc_io)
target_compile_definitions(drcmpc-oracle-check PRIVATE
  DRCMPC_DEFAULT_PLANNER_CONFIG="${PROJECT_SOURCE_DIR}/config/planner.json")
add_test(NAME oracle.check_cli
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/oracle_check_test.sh
                 $<TARGET_FILE:drcmpc-oracle-check> $<TARGET_FILE:drcmpc> ${PROJECT_SOURCE_DIR})
set_tests_properties(oracle.check_cli PROPERTIES TIMEOUT 300)
