add_executable(drcmpc main.cpp)
target_link_libraries(drcmpc PRIVATE drcmpc_core drcmpc_io drcmpc_trainer)
