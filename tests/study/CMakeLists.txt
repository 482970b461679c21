# The study: MMD estimator, configuration, seeds and shards, claims (library tests), and the
# drcmpc study / merge / report commands end to end (they run the built binary as a child).
function(drcmpc_study_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE drcmpc_study GTest::gtest_main)
  drcmpc_use_ipopt_tuning(${name})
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

# The study through a real Slurm: a one-node cluster on this machine (scripts/slurm-local.sh;
# Slurm and munge from scripts/packages.txt's [slurm] group) runs the smoke study as a job array
# with config/studies/slurm_array.sh, merges it in a dependent job, and requeues a cancelled
# task (tests/study/slurm_test.sh). About 2-3 minutes; a high COST starts it early, so that the
# rest of the suite runs beside it.
add_test(NAME study.slurm COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_test.sh
                                  $<TARGET_FILE:drcmpc> ${PROJECT_SOURCE_DIR})
set_tests_properties(study.slurm PROPERTIES LABELS slurm COST 50000 TIMEOUT 900)
