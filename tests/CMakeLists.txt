add_subdirectory(unit)
add_subdirectory(study)
add_subdirectory(install)  # cmake --install, then examples/embed/ built against the prefix
add_subdirectory(ros2)     # ros2/drcmpc_msgs/ against idl/drcmpc.idl
if(DRCMPC_BUILD_SERVICE)
  add_subdirectory(service)
  add_subdirectory(cyclone)  # Cyclone DDS's C client against the service (Fast DDS)
  add_subdirectory(browser)  # the dashboard, against the real service
  add_subdirectory(container)  # docker/Dockerfile with podman
endif()
