# The JSON edge of the library: model files and the versioned model store, plan requests and
# responses, scenarios and episode logs.
add_library(drcmpc_io plan_json.cpp model_json.cpp planner_config_json.cpp atomic_file.cpp
            model_store.cpp scenario_json.cpp episode_log.cpp process_pool.cpp fd_io.cpp wire_json.cpp
            command_line.cpp)
target_include_directories(drcmpc_io PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                                            $<INSTALL_INTERFACE:include/drcmpc>)
target_link_libraries(drcmpc_io PUBLIC drcmpc_core nlohmann_json::nlohmann_json)
set_target_properties(drcmpc_io PROPERTIES EXPORT_NAME io)
add_library(drcmpc::io ALIAS drcmpc_io)
