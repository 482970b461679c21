# Data and model making. The fixture model needs no solver; the full trainer comes later.
add_library(drcmpc_trainer dataset.cpp fixture_model.cpp data_generation.cpp)
target_include_directories(drcmpc_trainer PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drcmpc_trainer PUBLIC drcmpc_core drcmpc_io)
