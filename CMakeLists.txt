cmake_minimum_required(VERSION 3.25)
project(drcmpc VERSION 0.1.0 LANGUAGES CXX)

# Release by default: the planner's timing targets are Release figures.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(DRCMPC_BUILD_TESTS "Build the GoogleTest suite" ON)
option(DRCMPC_BUILD_BENCH "Build the Google Benchmark binaries" ON)

add_compile_options(-Wall -Wextra -Wpedantic)

find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)

add_compile_definitions(DRCMPC_VERSION="${PROJECT_VERSION}")

add_subdirectory(core)     # planning library: Eigen + Ipopt only
add_subdirectory(io)       # JSON edges: model files, requests, responses
add_subdirectory(trainer)  # model fixture / training
add_subdirectory(study)    # Monte Carlo study, MMD table, claims, report
add_subdirectory(cli)      # the `drcmpc` command

if(DRCMPC_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(DRCMPC_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
