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

# The README's deterministic tables are what the current build measures: the script trains the
# default model and runs the nine Scenario I episodes (a few minutes on 2 cores; a high COST
# starts it early, beside the rest of the suite).
add_test(NAME readme.figures
         COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/readme-figures.sh --check README.md)
set_tests_properties(readme.figures PROPERTIES
  ENVIRONMENT "DRCMPC_BIN=$<TARGET_FILE:drcmpc>" COST 40000 TIMEOUT 1200)

# The README's violations tables of the paper study are those of its committed summary
# (docs/results/paper-study/summary.csv): the study itself takes half an hour, its summary does not.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME readme.study_tables
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/readme-study-tables.py
                 --check README.md
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
