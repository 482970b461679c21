#pragma once
// POST /v1/predict: the CKME's mean prediction of one obstacle for a given ego plan, to look at
// what a model predicts without planning (docs/service.md):
//   {"model": "fixture@2" (optional), "ego": {px, py, theta, v}, "obstacle": {px, py, theta, v},
//    "positions": [[x, y], ...]}   planned ego positions p(1..N-1) (p(N), if given, is unused)
// answered with
//   {"model": {"name", "version"}, "predicted": [[x, y] x N],
//    "constant_velocity": [[x, y] x N]}
// the CKME mean (CMPC's prediction) and NMPC's, for steps 1..N.
#include <Eigen/Dense>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "core/model/bicycle.h"
#include "core/planner/planner_config.h"
#include "core/planner/request_validation.h"
#include "core/predict/fitted_ckme.h"
#include "wire/model_ref.h"

namespace drcmpc::service {

// The most planned positions a request may carry: the longest horizon any model may have bounds
// the work a request can ask for.
inline constexpr std::size_t kMaxPredictPositions = 200;

struct PredictRequest {
  std::optional<wire::ModelRef> model;
  State ego = State::Zero();
  State obstacle = State::Zero();
  std::vector<Eigen::Vector2d> positions;  // p(1..n) [m]
};

// Throws FieldError naming the field (the model reference too).
PredictRequest predictRequestFromJson(const nlohmann::json& j);
// The checks /v1/plan applies (core/planner/request_validation.h) to the ego and the obstacle:
// one validation for both routes. Throws FieldError naming the field ("obstacle.v").
void validatePredictRequest(const PredictRequest& request, const PlannerConfig& config,
                            const RequestBounds& bounds = {});
// Throws FieldError("positions") when fewer than N-1 positions are given for the model's N.
nlohmann::json predict(std::shared_ptr<const FittedCkme> model, const PredictRequest& request);

}  // namespace drcmpc::service
