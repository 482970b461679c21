add_subdirectory(oracle)  # the independent oracle of plans (docs/testing.md)
add_subdirectory(unit)
add_subdirectory(study)
add_subdirectory(install)  # cmake --install, then examples/embed/ built against the prefix
add_subdirectory(python)   # pytest over the Python module, its install and the worked example
add_subdirectory(ros2)     # ros2/drcmpc_msgs/ against idl/drcmpc.idl
if(DRCMPC_BUILD_SERVICE)
  add_subdirectory(service)
  add_subdirectory(cyclone)  # Cyclone DDS's C client against the service (Fast DDS)
  add_subdirectory(fuzz)  # the decoders of untrusted input, with ASan and UBSan
  add_subdirectory(browser)  # the dashboard, against the real service
  add_subdirectory(container)  # docker/Dockerfile with podman
endif()

# The README's measured blocks, each checked twice (tests/readme/readme_test.sh): the generating
# script's output now must be what the README holds, and tests/readme/check_*.py recompute what
# the README states from the raw data behind it (episode logs, the study's per-run rows).
# readme.figures: the script trains the default model and runs the nine Scenario I episodes (a
# few minutes on 2 cores; a high COST starts it early, beside the rest of the suite).
add_test(NAME readme.figures
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/readme/readme_test.sh figures)
set_tests_properties(readme.figures PROPERTIES
  ENVIRONMENT "DRCMPC_BIN=$<TARGET_FILE:drcmpc>" COST 40000 TIMEOUT 1200)

# readme.study_tables: the violations tables and the claims table of the paper study, against its
# committed summary (docs/results/paper-study/summary.csv): the study itself takes half an hour,
# its summary does not.
add_test(NAME readme.study_tables
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/readme/readme_test.sh study_tables)
