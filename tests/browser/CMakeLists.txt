# Dashboard tests (ctest names "browser."):
#   browser.dashboard_data  node's test runner on dashboard/js/data.js and figures.js (no browser)
#   browser.dashboard       Debian's Chromium, headless through playwright-core, against a real
#                           drcmpc-service (tests/browser/harness.mjs); screenshots in
#                           build/screenshots/
#   browser.dashboard_debugger  the same, for the planning-debugger features (issue 28): offline
#                           playback, solve ladder, horizon scrubber, URL state, downloads, compare
# Node.js, npm packages (scripts/dashboard-deps.sh) and Chromium come from scripts/build.sh.
# Registered whether or not node is found: without it they fail, saying so.
find_program(NODE_EXECUTABLE node)
if(NOT NODE_EXECUTABLE)
  message(WARNING "node not found: the dashboard tests will fail (scripts/install-deps.sh installs nodejs)")
  set(NODE_EXECUTABLE node)
endif()

add_test(NAME browser.dashboard_data
         COMMAND ${NODE_EXECUTABLE} --test ${CMAKE_CURRENT_SOURCE_DIR}/data.test.cjs)

add_test(NAME browser.dashboard
         COMMAND ${NODE_EXECUTABLE} --test --test-reporter=spec ${CMAKE_CURRENT_SOURCE_DIR}/dashboard.test.mjs)
set_tests_properties(browser.dashboard PROPERTIES
  TIMEOUT 300
  ENVIRONMENT "DRCMPC_SERVICE_BIN=$<TARGET_FILE:drcmpc-service>;DRCMPC_CLI_BIN=$<TARGET_FILE:drcmpc>;DRCMPC_SCREENSHOT_DIR=${CMAKE_BINARY_DIR}/screenshots")

add_test(NAME browser.dashboard_debugger
         COMMAND ${NODE_EXECUTABLE} --test --test-reporter=spec ${CMAKE_CURRENT_SOURCE_DIR}/debugger.test.mjs)
set_tests_properties(browser.dashboard_debugger PROPERTIES
  TIMEOUT 300
  ENVIRONMENT "DRCMPC_SERVICE_BIN=$<TARGET_FILE:drcmpc-service>;DRCMPC_CLI_BIN=$<TARGET_FILE:drcmpc>;DRCMPC_SCREENSHOT_DIR=${CMAKE_BINARY_DIR}/screenshots")
