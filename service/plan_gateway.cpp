#include "service/plan_gateway.h"

#include <cstdio>

#include "core/planner/planner.h"
#include "core/planner/request_validation.h"
#include "io/plan_json.h"

namespace drcmpc::service {
namespace {

// A refused request's strings as echoed (in the answer and the response log): the client's, of
// any length (a 100,000-character planner name over DDS came back whole), so cut to their
// limit with "..." after it.
std::string clipped(const std::string& text, std::size_t limit) {
  return text.size() <= limit ? text : text.substr(0, limit) + "...";
}

}  // namespace

PlanGateway::PlanGateway(PlannerConfig config, ModelRegistry& models, WorkerPool& pool,
                         ResponseLog& log, Metrics& metrics, std::string default_model,
                         RequestBounds bounds)
    : config_(std::move(config)),
      bounds_(bounds),
      models_(models),
      pool_(pool),
      log_(log),
      metrics_(metrics),
      default_model_(std::move(default_model)) {}

void PlanGateway::answer(const PlanRequest& request, Source source, const std::string& client_id,
                         std::shared_ptr<const ServedModel> model, PlanResponse& response,
                         const std::function<void(PlanOutcome&&)>& done) {
  const nlohmann::json model_json =
      model ? nlohmann::json{{"name", model->name}, {"version", model->version}}
            : nlohmann::json(nullptr);
  // A refused request changes nothing, the log included: only computed plans are logged. The
  // response is serialised once, for the log line and for the HTTP answer.
  std::string response_json;
  if (response.status != PlanStatus::Invalid) {
    response_json = toJson(response).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    try {
      log_.appendPlan(
          toString(source), client_id, model_json,
          toJson(request).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace),
          response_json);
    } catch (const std::exception& e) {
      // The client still gets its plan; the failure shows on stderr.
      std::fprintf(stderr, "drcmpc-service: %s\n", e.what());
    }
  }
  metrics_.planResponse(toString(source), request.planner, toString(response.status),
                        response.solve_ms);
  PlanOutcome out;
  out.kind = PlanOutcome::Kind::Answered;
  out.response = std::move(response);
  out.response_json = std::move(response_json);
  out.model = std::move(model);
  done(std::move(out));
}

void PlanGateway::submit(PlanCall call, std::function<void(PlanOutcome&&)> done) {
  auto refuse = [&](int status, const char* code, const std::string& message,
                    const std::string& field) {
    metrics_.refusal(toString(call.source), code);
    PlanOutcome out;
    out.kind = PlanOutcome::Kind::Refused;
    out.http_status = status;
    out.code = code;
    out.message = message;
    out.field = field;
    out.response.request_id = clipped(call.request.request_id, RequestLimits::kMaxRequestIdLength);
    out.response.planner = clipped(call.request.planner, RequestLimits::kMaxPlannerNameLength);
    done(std::move(out));
  };
  auto invalid = [&](std::shared_ptr<const ServedModel> model, const std::string& field,
                     const std::string& message) {
    PlanResponse r;
    r.request_id = clipped(call.request.request_id, RequestLimits::kMaxRequestIdLength);
    r.planner = clipped(call.request.planner, RequestLimits::kMaxPlannerNameLength);
    r.status = PlanStatus::Invalid;
    r.field = field;
    r.message = field + ": " + message;
    answer(call.request, call.source, call.client_id, std::move(model), r, done);
  };

  std::shared_ptr<const ServedModel> model;
  if (call.model) {
    try {
      model = models_.resolve(*call.model);
    } catch (const StoreError& e) {
      // The store says which part is missing: a model that exists without that version is
      // unknown_version (as activate says), so a client can tell a typo from a stale version.
      if (e.kind() == StoreError::Kind::NotFound && e.field() == "version")
        return refuse(404, "unknown_version", "model: '" + call.model->text() + "': " + e.what(),
                      "model");
      if (e.kind() == StoreError::Kind::NotFound)
        return refuse(404, "unknown_model",
                      "model: '" + call.model->text() + "' is not in the model store", "model");
      return refuse(400, "invalid_request",
                    "model: '" + call.model->text() + "' cannot be loaded (" + e.what() + ")",
                    "model");
    }
  } else {
    model = models_.active(default_model_);
  }

  PlannerKind kind;
  try {
    kind = plannerKindFromName(call.request.planner);
  } catch (const std::exception&) {
    // Echo only the start of it: the name is the client's, of any length.
    const std::string& name = call.request.planner;
    return invalid(model, "planner",
                   "'" + (name.size() > 40 ? name.substr(0, 40) + "..." : name) +
                       "' is not a planner (nmpc, cmpc or drcmpc)");
  }
  if (kind != PlannerKind::Nmpc && !model)
    return invalid(model, "model",
                   "planner '" + call.request.planner +
                       "' needs a CKME model and the default "
                       "model '" +
                       default_model_ + "' does not exist");
  if (auto error = validateRequest(call.request, config_, bounds_))
    return invalid(model, error->field, error->message);

  PlanJob job;
  job.request = std::move(call.request);
  job.model = model;
  job.source = call.source;
  job.client_id = call.client_id;
  job.done = [this, done](const PlanJob& j, PlanResponse& response) {
    answer(j.request, j.source, j.client_id, j.model, response, done);
  };
  const bool admitted = call.blocking ? pool_.run(job) : pool_.trySubmit(job);
  if (!admitted) {
    call.request = std::move(job.request);  // untouched by a refused trySubmit
    return refuse(503, "busy",
                  "all " + std::to_string(pool_.workers()) + " workers are busy and " +
                      std::to_string(pool_.capacity()) + " requests are waiting; retry shortly",
                  "");
  }
}

}  // namespace drcmpc::service
