#include "service/openapi_document.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "core/planner/request_validation.h"
#include "service/predict_request.h"
#include "wire/client_id.h"

namespace drcmpc::service {

extern const char kOpenApiTemplate[];  // service/openapi.json (cmake/embed_text.cmake)

namespace {

using json = nlohmann::ordered_json;  // the document keeps the file's order
using L = RequestLimits;

// One request limit: the schema keyword at a path below /components/schemas, and the value the
// server validates with.
struct SchemaLimit {
  const char* schema;   // JSON pointer below /components/schemas
  const char* keyword;  // minimum | maximum | maxLength | minItems | maxItems
  json (*value)(const PlannerConfig&, const RequestBounds&);
};

// Every limit of the request schemas that validation enforces. A limit the server checks that
// is missing here is a document that accepts what the server refuses (the request-side test in
// tests/service/openapi_requests.cjs sends such requests); one here whose schema path is gone
// stops the service at start.
const SchemaLimit kSchemaLimits[] = {
    {"/PlanRequest/properties/request_id", "maxLength",
     [](const PlannerConfig&, const RequestBounds&) { return json(L::kMaxRequestIdLength); }},
    {"/PlanRequest/properties/client_id", "maxLength",
     [](const PlannerConfig&, const RequestBounds&) { return json(wire::kMaxClientIdLength); }},
    {"/PlanRequest/properties/obstacles", "maxItems",
     [](const PlannerConfig& c, const RequestBounds&) { return json(c.max_obstacles); }},
    {"/PlanRequest/properties/v_ref", "minimum",
     [](const PlannerConfig& c, const RequestBounds&) { return json(c.state_bounds.lo[kV]); }},
    {"/PlanRequest/properties/v_ref", "maximum",
     [](const PlannerConfig& c, const RequestBounds&) { return json(c.state_bounds.hi[kV]); }},
    {"/PlanRequest/properties/y_ref", "minimum",
     [](const PlannerConfig& c, const RequestBounds&) { return json(c.state_bounds.lo[kPy]); }},
    {"/PlanRequest/properties/y_ref", "maximum",
     [](const PlannerConfig& c, const RequestBounds&) { return json(c.state_bounds.hi[kPy]); }},
    {"/EgoState/properties/px", "minimum",
     [](const PlannerConfig& c, const RequestBounds& b) {
       return json(std::max(c.state_bounds.lo[kPx], -b.max_position));
     }},
    {"/PlanRequest/properties/goal/properties/px", "minimum",
     [](const PlannerConfig&, const RequestBounds& b) { return json(-b.max_position); }},
    {"/PlanRequest/properties/goal/properties/px", "maximum",
     [](const PlannerConfig&, const RequestBounds& b) { return json(b.max_position); }},
    {"/EgoState/properties/px", "maximum",
     [](const PlannerConfig& c, const RequestBounds& b) {
       return json(std::min(c.state_bounds.hi[kPx], b.max_position));
     }},
    {"/EgoState/properties/py", "minimum",
     [](const PlannerConfig& c, const RequestBounds& b) {
       return json(std::max(c.state_bounds.lo[kPy], -b.max_position));
     }},
    {"/PlanRequest/properties/goal/properties/py", "minimum",
     [](const PlannerConfig&, const RequestBounds& b) { return json(-b.max_position); }},
    {"/PlanRequest/properties/goal/properties/py", "maximum",
     [](const PlannerConfig&, const RequestBounds& b) { return json(b.max_position); }},
    {"/EgoState/properties/py", "maximum",
     [](const PlannerConfig& c, const RequestBounds& b) {
       return json(std::min(c.state_bounds.hi[kPy], b.max_position));
     }},
    {"/EgoState/properties/theta", "minimum",
     [](const PlannerConfig& c, const RequestBounds&) { return json(c.state_bounds.lo[kTheta]); }},
    {"/EgoState/properties/theta", "maximum",
     [](const PlannerConfig& c, const RequestBounds&) { return json(c.state_bounds.hi[kTheta]); }},
    {"/EgoState/properties/v", "minimum",
     [](const PlannerConfig& c, const RequestBounds&) { return json(c.state_bounds.lo[kV]); }},
    {"/EgoState/properties/v", "maximum",
     [](const PlannerConfig& c, const RequestBounds&) { return json(c.state_bounds.hi[kV]); }},
    {"/Control/properties/a", "minimum",
     [](const PlannerConfig& c, const RequestBounds&) {
       return json(c.control_bounds.lo[kAccel]);
     }},
    {"/Control/properties/a", "maximum",
     [](const PlannerConfig& c, const RequestBounds&) {
       return json(c.control_bounds.hi[kAccel]);
     }},
    {"/Control/properties/delta", "minimum",
     [](const PlannerConfig& c, const RequestBounds&) {
       return json(c.control_bounds.lo[kSteer]);
     }},
    {"/Control/properties/delta", "maximum",
     [](const PlannerConfig& c, const RequestBounds&) {
       return json(c.control_bounds.hi[kSteer]);
     }},
    {"/ObstacleState/properties/theta", "minimum",
     [](const PlannerConfig&, const RequestBounds&) { return json(-L::kMaxHeading); }},
    {"/ObstacleState/properties/theta", "maximum",
     [](const PlannerConfig&, const RequestBounds&) { return json(L::kMaxHeading); }},
    {"/ObstacleState/properties/v", "maximum",
     [](const PlannerConfig&, const RequestBounds& b) { return json(b.max_obstacle_speed); }},
    {"/PlanRequest/properties/epsilon/oneOf/0", "maximum",
     [](const PlannerConfig&, const RequestBounds& b) { return json(b.max_epsilon); }},
    {"/PlanRequest/properties/alpha", "minimum",
     [](const PlannerConfig&, const RequestBounds& b) { return json(b.min_alpha); }},
    {"/PlanRequest/properties/alpha", "exclusiveMinimum",
     [](const PlannerConfig&, const RequestBounds&) { return json(false); }},
    {"/PlanRequest/properties/d_safe", "maximum",
     [](const PlannerConfig&, const RequestBounds& b) { return json(b.max_d_safe); }},
    {"/PredictRequest/properties/positions/items/items", "minimum",
     [](const PlannerConfig&, const RequestBounds& b) { return json(-b.max_position); }},
    {"/PredictRequest/properties/positions/items/items", "maximum",
     [](const PlannerConfig&, const RequestBounds& b) { return json(b.max_position); }},
    {"/Obstacle/allOf/1/properties/id/oneOf/0", "maxLength",
     [](const PlannerConfig&, const RequestBounds&) { return json(L::kMaxObstacleIdLength); }},
    {"/ObstacleState/properties/class", "maxLength",
     [](const PlannerConfig&, const RequestBounds&) { return json(L::kMaxObstacleIdLength); }},
    {"/PredictRequest/properties/positions", "minItems",
     [](const PlannerConfig& c, const RequestBounds&) { return json(std::max(c.horizon - 1, 0)); }},
    {"/PredictRequest/properties/positions", "maxItems",
     [](const PlannerConfig&, const RequestBounds&) { return json(kMaxPredictPositions); }},
};

}  // namespace

json openApiDocument(const PlannerConfig& planner, const RequestBounds& bounds) {
  json doc = json::parse(kOpenApiTemplate);
  doc["info"]["version"] = DRCMPC_VERSION;
  for (const SchemaLimit& limit : kSchemaLimits) {
    const json::json_pointer at(std::string("/components/schemas") + limit.schema);
    if (!doc.contains(at) || !doc.at(at).is_object())
      throw std::logic_error(std::string("openapi: no schema at ") + at.to_string());
    doc.at(at)[limit.keyword] = limit.value(planner, bounds);
  }
  return doc;
}

}  // namespace drcmpc::service
