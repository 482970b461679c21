add_subdirectory(unit)
if(DRCMPC_BUILD_SERVICE)
  add_subdirectory(service)
endif()
