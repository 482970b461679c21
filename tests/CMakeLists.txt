add_subdirectory(unit)
add_subdirectory(study)
if(DRCMPC_BUILD_SERVICE)
  add_subdirectory(service)
  add_subdirectory(fuzz)  # the decoders of untrusted input, with ASan and UBSan
  add_subdirectory(browser)  # the dashboard, against the real service
  add_subdirectory(container)  # docker/Dockerfile with podman
endif()
