# Data and model making: the fixture model, and the trainer's fitting math (no I/O).
add_library(drcmpc_trainer
  dataset.cpp
  fixture_model.cpp
  gp_length_scale.cpp
  subset_search.cpp
  epsilon_bootstrap.cpp
  ckme_fit.cpp
)
target_include_directories(drcmpc_trainer PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drcmpc_trainer PUBLIC drcmpc_core)
find_package(Threads REQUIRED)
target_link_libraries(drcmpc_trainer PRIVATE Threads::Threads)
