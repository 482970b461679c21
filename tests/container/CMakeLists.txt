# The container test: docker/Dockerfile built and run with podman (scripts/container-test.sh),
# with this build's programs (--binaries: compiled once, on the host, not again in the image).
# It is the longest test (a Debian base image and its packages): a high COST makes ctest start
# it first, so the rest of the suite runs beside it.
# Its plan from the host goes through the independent oracle (drcmpc-oracle-check).
add_test(NAME container.podman COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/container-test.sh
                                       --binaries ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}
                                       --oracle-check $<TARGET_FILE:drcmpc-oracle-check>)
set_tests_properties(container.podman PROPERTIES COST 100000 TIMEOUT 2700 LABELS container)
