#pragma once
// The one path every plan request takes, from HTTP and DDS alike: resolve the model it names
// (holding that version until the response is written), validate it before it can occupy a
// worker, queue it (or refuse at once when the queue is full), and on the worker log the request
// and the computed plan as one line and count it. The edges only translate their wire format to a
// PlanCall and a PlanOutcome back.
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "core/planner/plan_types.h"
#include "core/planner/planner_config.h"
#include "core/planner/request_validation.h"
#include "service/metrics.h"
#include "service/model_registry.h"
#include "service/response_log.h"
#include "service/worker_pool.h"
#include "wire/model_ref.h"

namespace drcmpc::service {

struct PlanCall {
  PlanRequest request;
  std::optional<wire::ModelRef> model;  // none: the default model
  Source source = Source::Http;
  std::string client_id;
  // true: solve on the calling thread (it may block; HTTP handlers). false: on a pool thread
  // (the DDS listener must not block).
  bool blocking = true;
};

struct PlanOutcome {
  // Answered: a PlanResponse exists; it was logged unless its status is "invalid" (a request
  // that fails validation changes nothing, the log included).
  // Refused: no plan was attempted (busy, unknown model); nothing was logged.
  enum class Kind { Answered, Refused };
  Kind kind = Kind::Answered;
  PlanResponse response;
  std::string response_json;  // Answered and not invalid: toJson(response), compact
  std::shared_ptr<const ServedModel> model;
  // Refused only:
  int http_status = 0;  // 404 unknown model, 503 busy
  std::string code;     // unknown_model | unknown_version | busy
  std::string message;
  std::string field;
};

class PlanGateway {
 public:
  PlanGateway(PlannerConfig config, ModelRegistry& models, WorkerPool& pool, ResponseLog& log,
              Metrics& metrics, std::string default_model, RequestBounds bounds = {});

  // done runs exactly once, before submit returns when call.blocking (or the request is refused),
  // on a pool thread otherwise. It must not throw.
  void submit(PlanCall call, std::function<void(PlanOutcome&&)> done);

 private:
  void answer(const PlanRequest& request, Source source, const std::string& client_id,
              std::shared_ptr<const ServedModel> model, PlanResponse& response,
              const std::function<void(PlanOutcome&&)>& done);

  const PlannerConfig config_;
  const RequestBounds bounds_;  // the service's request_bounds
  ModelRegistry& models_;
  WorkerPool& pool_;
  ResponseLog& log_;
  Metrics& metrics_;
  const std::string default_model_;
};

}  // namespace drcmpc::service
