# The container test: docker/Dockerfile built and run with podman (scripts/container-test.sh).
# It is the longest test (a Debian base image, packages and a compile inside the image): a high
# COST makes ctest start it first, so the rest of the suite runs beside it.
add_test(NAME container.podman COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/container-test.sh)
set_tests_properties(container.podman PROPERTIES COST 100000 TIMEOUT 2700 LABELS container)
