add_executable(drcmpc main.cpp args.cpp cmd_simulate.cpp cmd_train.cpp cmd_study.cpp
               cmd_report.cpp study_progress.cpp dial_table.cpp)
target_link_libraries(drcmpc PRIVATE drcmpc_core drcmpc_io drcmpc_trainer drcmpc_study)
drcmpc_use_ipopt_tuning(drcmpc)
