#include "service/predict_request.h"

#include <cmath>
#include <set>

#include "core/planner/request_validation.h"
#include "core/predict/context.h"
#include "io/json_field_error.h"
#include "io/json_read.h"

namespace drcmpc::service {
namespace {

using nlohmann::json;

// An obstacle may carry its id (of any type) and its class, as in a plan request: both unused
// here, the class still a name of at most the id length (as a plan request's).
State state(const json& j, const std::string& field, bool may_have_id) {
  auto it = j.find(field);
  if (it == j.end()) throw FieldError(field, "is missing");
  if (!it->is_object()) throw FieldError(field, "must be an object");
  for (auto k = it->begin(); k != it->end(); ++k)
    if (k.key() != "px" && k.key() != "py" && k.key() != "theta" && k.key() != "v" &&
        !(may_have_id && (k.key() == "id" || k.key() == "class")))
      throw FieldError(field + "." + k.key(), "is not a state field (px, py, theta, v)");
  if (auto c = it->find("class"); may_have_id && c != it->end())
    if (!c->is_string() || c->get<std::string>().size() > RequestLimits::kMaxObstacleIdLength)
      throw FieldError(field + ".class", "must be a string of at most " +
                                             std::to_string(RequestLimits::kMaxObstacleIdLength) +
                                             " characters");
  using json_read::number;  // finite, or FieldError "field.key"
  return {number(*it, "px", field), number(*it, "py", field), number(*it, "theta", field),
          number(*it, "v", field)};
}

json point(const Eigen::Vector2d& p) { return json::array({p.x(), p.y()}); }

}  // namespace

PredictRequest predictRequestFromJson(const json& j) {
  static const std::set<std::string> known = {"model", "ego", "obstacle", "positions"};
  for (auto it = j.begin(); it != j.end(); ++it)
    if (!known.count(it.key()))
      throw FieldError(it.key().empty() ? "\"\"" : it.key(), "is not a known predict field");
  PredictRequest r;
  if (auto m = j.find("model"); m != j.end() && !m->is_null()) {
    if (!m->is_string())
      throw FieldError("model", "must be a string: \"name\" or \"name@version\"");
    r.model = wire::parseModelRef(m->get<std::string>());
  }
  r.ego = state(j, "ego", false);
  r.obstacle = state(j, "obstacle", true);
  auto p = j.find("positions");
  if (p == j.end()) throw FieldError("positions", "is missing");
  if (!p->is_array()) throw FieldError("positions", "must be an array of [x, y] pairs");
  if (p->size() > kMaxPredictPositions)
    throw FieldError("positions", "has " + std::to_string(p->size()) + " entries, at most " +
                                      std::to_string(kMaxPredictPositions) + " are allowed");
  for (std::size_t k = 0; k < p->size(); ++k) {
    const std::string f = "positions[" + std::to_string(k) + "]";
    const json& e = (*p)[k];
    if (!e.is_array() || e.size() != 2 || !e[0].is_number() || !e[1].is_number())
      throw FieldError(f, "must be an [x, y] pair of numbers");
    const Eigen::Vector2d v(e[0].get<double>(), e[1].get<double>());
    if (!v.allFinite()) throw FieldError(f, "must be finite");
    r.positions.push_back(v);
  }
  return r;
}

void validatePredictRequest(const PredictRequest& p, const PlannerConfig& config,
                            const RequestBounds& bounds) {
  for (std::size_t k = 0; k < p.positions.size(); ++k)
    if (p.positions[k].cwiseAbs().maxCoeff() > bounds.max_position) {
      char text[32];
      std::snprintf(text, sizeof text, "%g", bounds.max_position);
      throw FieldError("positions[" + std::to_string(k) + "]",
                       std::string("must lie within ") + text +
                           " m of the origin in x and y (request_bounds.max_position_m)");
    }
  PlanRequest r;
  r.ego = p.ego;
  r.obstacles.push_back({"obstacle", p.obstacle});
  if (auto error = validateRequest(r, config, bounds)) {
    std::string field = error->field;
    if (field.rfind("obstacles[0]", 0) == 0) field = "obstacle" + field.substr(12);
    throw FieldError(field, error->message);
  }
}

json predict(std::shared_ptr<const FittedCkme> fitted, const PredictRequest& r) {
  const FittedCkme& model = *fitted;
  const int N = model.horizon();
  if (static_cast<int>(r.positions.size()) < N - 1)
    throw FieldError("positions", "has " + std::to_string(r.positions.size()) +
                                      " entries; model '" + model.model().name +
                                      "' has N = " + std::to_string(N) + " and needs p(1..N-1), " +
                                      std::to_string(N - 1) + " positions");
  CkmePredictor predictor(fitted);  // per request: it only holds workspace
  predictor.prepare(r.ego, r.obstacle);
  Eigen::VectorXd plan(2 * std::max(N - 1, 0));
  for (int k = 0; k < N - 1; ++k) plan.segment<2>(2 * k) = r.positions[static_cast<size_t>(k)];
  json predicted = json::array(), cv = json::array();
  for (int i = 1; i <= N; ++i) {
    const int n = predictor.dependence(i);
    predicted.push_back(point(predictor.mean(i, plan.head(2 * n), nullptr)));
    cv.push_back(point(constantVelocityPosition(r.obstacle, i, model.model().dt)));
  }
  return {{"model", {{"name", model.model().name}, {"version", model.model().version}}},
          {"predicted", predicted},
          {"constant_velocity", cv}};
}

}  // namespace drcmpc::service
