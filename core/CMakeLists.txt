# The planning library. Links Eigen and Ipopt only: no DDS, HTTP or JSON in here.
add_library(drcmpc_core
  model/bicycle.cpp
  predict/rbf_kernel.cpp
  predict/ckme_model.cpp
  predict/ckme_step.cpp
  predict/context.cpp
  predict/obstacle_predictor.cpp
  predict/fitted_ckme.cpp
  predict/reachable_set.cpp
  risk/embedding_features.cpp
  risk/barrier_core.cpp
  risk/certified_bound.cpp
  risk/simplex_distance.cpp
  risk/ball_centre.cpp
  risk/saturation_radius.cpp
  risk/dr_cvar_constraint.cpp
  risk/smoothed_certificate.cpp
  risk/dr_condensed_constraint.cpp
  risk/reachable_support.cpp
  risk/sample_losses.cpp
  ocp/nlp.cpp
  ocp/ocp_layout.cpp
  ocp/tracking_cost.cpp
  ocp/certificate_regularization.cpp
  ocp/dynamics_constraint.cpp
  ocp/safety_constraint.cpp
  solver/ipopt_solver.cpp
  planner/request_validation.cpp
  planner/plan_status.cpp
  planner/braking_plan.cpp
  planner/safety_kinds.cpp
  planner/point_safety_set.cpp
  planner/lifted_dr_set.cpp
  planner/condensed_dr_set.cpp
  planner/problem.cpp
  planner/plan_check.cpp
  planner/solve_ladder.cpp
  planner/mpc_planner.cpp
  planner/planner_suite.cpp
  sim/behavior.cpp
  sim/scenario.cpp
  sim/episode.cpp
  sim/simulator.cpp
)
# Headers are included as "core/...": the source tree here, <prefix>/include/drcmpc when installed.
target_include_directories(drcmpc_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                                              $<INSTALL_INTERFACE:include/drcmpc>)
target_link_libraries(drcmpc_core PUBLIC Eigen3::Eigen PRIVATE PkgConfig::IPOPT)
# No global side effects: what a program may want to change process-wide for Ipopt (its timers,
# the allocator) is tuning/, which programs link by choice.
# drcmpc::core, the name other projects link after find_package(drcmpc) (cmake/install.cmake).
set_target_properties(drcmpc_core PROPERTIES EXPORT_NAME core)
add_library(drcmpc::core ALIAS drcmpc_core)
