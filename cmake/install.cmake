# `cmake --install build --prefix P`: the planning library (drcmpc::core), its JSON edge
# (drcmpc::io) and their headers, with a package configuration, so that another CMake project
# does find_package(drcmpc REQUIRED) and links drcmpc::core / drcmpc::io (examples/embed/).
# The version is the project's (the top-level project() call): the same string as
# `drcmpc --version`, `drcmpc-service --version`, /v1/health's "version" and drcmpc_VERSION.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(drcmpc_install_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/drcmpc)

install(TARGETS drcmpc_core drcmpc_io EXPORT drcmpcTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
# Headers keep their source paths ("core/planner/planner.h", "io/plan_json.h") under
# include/drcmpc, the include directory the targets carry when installed.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/core ${PROJECT_SOURCE_DIR}/io
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/drcmpc
        FILES_MATCHING PATTERN "*.h")
install(EXPORT drcmpcTargets NAMESPACE drcmpc:: DESTINATION ${drcmpc_install_cmake_dir})

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/drcmpcConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/drcmpcConfig.cmake
                              INSTALL_DESTINATION ${drcmpc_install_cmake_dir})
# SameMinorVersion: before 1.0 a minor release may change the API.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/drcmpcConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/drcmpcConfig.cmake
              ${PROJECT_BINARY_DIR}/drcmpcConfigVersion.cmake
        DESTINATION ${drcmpc_install_cmake_dir})
