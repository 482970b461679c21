#pragma once
// The OpenAPI document GET /v1/openapi.json serves: service/openapi.json (compiled in), with
// info.version the project's version and every request limit the server validates written from
// the values it validates with (core RequestLimits, the planner configuration, the client-id
// rule, the predict limits), through one table (kSchemaLimits in openapi_document.cpp). A
// service configured with other bounds serves those bounds. With the default configuration the
// document equals service/openapi.json byte for value (tests/service/service_openapi_test.cpp),
// so the checked-in file is what clients fetch and cannot drift from the validation.
#include <nlohmann/json.hpp>

#include "core/planner/planner_config.h"
#include "core/planner/request_validation.h"

namespace drcmpc::service {

nlohmann::ordered_json openApiDocument(const PlannerConfig& planner,
                                       const RequestBounds& bounds = {});

}  // namespace drcmpc::service
