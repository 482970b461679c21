# The planner as a library: install this build into a temporary prefix, then configure, build and
# run examples/embed/ against that prefix alone (tests/install/embed_test.sh).
set(embed_test_args ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} $<TARGET_FILE:drcmpc>
                    $<TARGET_FILE:drcmpc-oracle-check>)
if(DRCMPC_BUILD_SERVICE)
  list(APPEND embed_test_args $<TARGET_FILE:drcmpc-service>)
endif()
add_test(NAME install.embed_example COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/embed_test.sh
                                            ${embed_test_args})
# The example compiles with this build's compiler launcher (ccache), if it has one.
set_tests_properties(install.embed_example PROPERTIES TIMEOUT 600 LABELS install
  ENVIRONMENT "DRCMPC_EMBED_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}")
