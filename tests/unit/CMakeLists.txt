# One binary per concept; every test is registered with ctest through gtest_discover_tests.
function(drcmpc_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE drcmpc_core drcmpc_io drcmpc_trainer GTest::gtest_main)
  drcmpc_use_ipopt_tuning(${name})  # time solves as the programs do
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  # Tests read the repository's own files (config/scenarios/...).
  target_compile_definitions(${name} PRIVATE DRCMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

drcmpc_test(ocp_derivatives_test)
# Every test is registered unconditionally: a missing source stops the configure step, loudly,
# instead of the test vanishing from the suite.
drcmpc_test(certified_bound_test)
drcmpc_test(smoothed_certificate_test)
drcmpc_test(model_kernel_test)
drcmpc_test(ckme_test)
drcmpc_test(planner_test)
drcmpc_test(solve_ladder_test)
drcmpc_test(json_io_test)
drcmpc_test(json_strict_test)
drcmpc_test(simplex_distance_test)
drcmpc_test(simulator_test)
drcmpc_test(scenario_io_test)
drcmpc_test(model_store_test)
drcmpc_test(trainer_fit_test)
drcmpc_test(training_test)
drcmpc_test(process_pool_test)
drcmpc_test(reachable_support_test)
drcmpc_test(dial_test)
# The CLI's table of the dial's range (cli/dial_table.h), on its own.
drcmpc_test(dial_table_test)
target_sources(dial_table_test PRIVATE ${PROJECT_SOURCE_DIR}/cli/dial_table.cpp)
target_include_directories(dial_table_test PRIVATE ${PROJECT_SOURCE_DIR})
# The family's generator is the benchmark's own (bench/), compiled in so that tests need no bench.
drcmpc_test(independent_instances_test)
target_sources(independent_instances_test PRIVATE ${PROJECT_SOURCE_DIR}/bench/independent_instances.cpp)
# The family's fixed 20-instance subset, without tuning/: its solve limit is Ipopt's CPU time, so
# that the outcomes do not depend on the machine's load.
add_executable(family_subset_test family_subset_test.cpp ${PROJECT_SOURCE_DIR}/bench/independent_instances.cpp)
target_link_libraries(family_subset_test PRIVATE drcmpc_core drcmpc_io drcmpc_test_oracle GTest::gtest_main)
target_include_directories(family_subset_test PRIVATE ${PROJECT_SOURCE_DIR})
gtest_discover_tests(family_subset_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# Every solved plan of the planner, ladder and closed-loop tests goes through the independent
# oracle (tests/oracle, docs/testing.md).
drcmpc_test(closed_loop_oracle_test)
foreach(t planner_test solve_ladder_test reachable_support_test simplex_distance_test
          closed_loop_oracle_test)
  target_link_libraries(${t} PRIVATE drcmpc_test_oracle)
endforeach()

# The core library has no global side effects; the programs opt into tuning/ (docs/design.md,
# decision 10).
add_test(NAME CoreLibrary.NoGlobalSideEffects
         COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DCORE_LIB=$<TARGET_FILE:drcmpc_core>
                 -DPROGRAM=$<TARGET_FILE:drcmpc> -P ${CMAKE_CURRENT_SOURCE_DIR}/core_side_effects.cmake)
