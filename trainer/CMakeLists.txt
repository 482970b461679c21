# Data and model making: the fixture model, interaction data generation, the fitting math, and
# training jobs against a model store.
add_library(drcmpc_trainer
  dataset.cpp
  fixture_model.cpp
  gp_length_scale.cpp
  subset_search.cpp
  epsilon_bootstrap.cpp
  ckme_fit.cpp
  data_generation.cpp
  train_config.cpp
  training.cpp
  model_update.cpp
)
target_include_directories(drcmpc_trainer PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drcmpc_trainer PUBLIC drcmpc_core drcmpc_io)
find_package(Threads REQUIRED)
target_link_libraries(drcmpc_trainer PRIVATE Threads::Threads)
