# The JSON edge of the library: model files and the versioned model store, plan requests and
# responses, scenarios and episode logs.
add_library(drcmpc_io plan_json.cpp model_json.cpp planner_config_json.cpp atomic_file.cpp
            model_store.cpp scenario_json.cpp episode_log.cpp process_pool.cpp fd_io.cpp wire_json.cpp
            command_line.cpp)
target_include_directories(drcmpc_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drcmpc_io PUBLIC drcmpc_core nlohmann_json::nlohmann_json)
