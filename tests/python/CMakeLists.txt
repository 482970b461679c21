# pytest over the Python module (python/, docs/python.md): one ctest test per file, each running
# `python3 -m pytest FILE` with the build tree's package first on PYTHONPATH. pytest and numpy
# are required packages (scripts/packages.txt): a missing one fails the test, it never skips.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(drcmpc_python_tests
  test_planner
  test_bit_equality
  test_threads
  test_model_store
  test_simulate
  test_train
  test_study
  test_install
  test_stubs
  test_worked_example)
foreach(t ${drcmpc_python_tests})
  add_test(NAME python.${t}
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/${t}.py)
  set_tests_properties(python.${t} PROPERTIES LABELS python TIMEOUT 900
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;DRCMPC_BIN=$<TARGET_FILE:drcmpc>;DRCMPC_SOURCE_DIR=${PROJECT_SOURCE_DIR};DRCMPC_BUILD_DIR=${PROJECT_BINARY_DIR};MPLBACKEND=Agg")
endforeach()
