# The container test: docker/Dockerfile built and run with podman (scripts/container-test.sh).
# RUN_SERIAL: it compiles the project inside the image, with every core.
add_test(NAME container.podman COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/container-test.sh)
set_tests_properties(container.podman PROPERTIES RUN_SERIAL TRUE TIMEOUT 2400 LABELS container)
