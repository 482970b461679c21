# A project of its own that plans with an installed drcmpc:
#   cmake -S examples/embed -B embed-build -DCMAKE_PREFIX_PATH=<drcmpc's install prefix>
#   cmake --build embed-build && embed-build/embed_plan MODEL.json
cmake_minimum_required(VERSION 3.25)
project(drcmpc_embed LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(drcmpc 0.1 REQUIRED)  # finds Eigen, Ipopt and nlohmann_json for us

add_executable(embed_plan main.cpp)
target_link_libraries(embed_plan PRIVATE drcmpc::core drcmpc::io)
target_compile_definitions(embed_plan PRIVATE DRCMPC_PACKAGE_VERSION="${drcmpc_VERSION}")
