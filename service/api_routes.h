#pragma once
// Every HTTP route of the API, in one table: the server registers exactly these (it refuses to
// start otherwise), service/openapi.json documents exactly these (tests/service check both), and
// /metrics labels requests by these templates.
#include <string>
#include <vector>

namespace drcmpc::service {

struct ApiRoute {
  const char* method;  // GET | POST
  const char* path;    // OpenAPI template: {name} matches one non-empty path segment
};

inline constexpr ApiRoute kApiRoutes[] = {
    {"GET", "/v1/health"},
    {"POST", "/v1/plan"},
    {"POST", "/v1/predict"},
    {"GET", "/v1/models"},
    {"GET", "/v1/models/{name}"},
    {"GET", "/v1/models/{name}/versions"},
    {"POST", "/v1/models/{name}/activate"},
    {"POST", "/v1/train"},
    {"GET", "/v1/jobs/{id}"},
    {"GET", "/v1/log"},
    {"GET", "/v1/openapi.json"},  // this API's OpenAPI document (service/openapi_document.h)
    {"GET", "/metrics"},
    {"GET", "/"},  // the dashboard; every other GET path outside /v1 is a file below it
};

// Whether path matches the template (segment by segment).
bool matchesTemplate(const std::string& templ, const std::string& path);
// The methods some route allows on path (empty: no route has that path).
std::vector<std::string> methodsForPath(const std::string& path);
// The /metrics label of a request path: its route template, "static" for dashboard files,
// "unmatched" otherwise.
std::string routeLabel(const std::string& method, const std::string& path);
// std::regex text for httplib: {x} becomes ([^/]+).
std::string templateRegex(const std::string& templ);

}  // namespace drcmpc::service
