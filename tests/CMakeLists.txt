add_subdirectory(unit)
if(DRCMPC_BUILD_SERVICE)
  add_subdirectory(service)
  add_subdirectory(browser)  # the dashboard, against the real service
endif()
