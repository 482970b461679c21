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
