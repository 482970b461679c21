# The Monte Carlo study: configuration, runner (resumable, sharded), summaries, the MMD table,
# the claims and the report with its SVG figures. Links the trainer for fixture models only.
add_library(drcmpc_study
  study_config.cpp
  study_config_json.cpp
  study_models.cpp
  study_manifest.cpp
  run_plan.cpp
  run_row.cpp
  mmd.cpp
  mmd_table.cpp
  stats.cpp
  text_format.cpp
  claims.cpp
  study_outputs.cpp
  study_runner.cpp
  study_merge.cpp
  report/svg.cpp
  report/box_plot.cpp
  report/line_chart.cpp
  report/trajectory_figure.cpp
  report/report.cpp
)
target_include_directories(drcmpc_study PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drcmpc_study PUBLIC drcmpc_core drcmpc_io drcmpc_trainer)
