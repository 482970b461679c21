#pragma once
// The models the service plans with. A request takes a shared_ptr to one ServedModel when it is
// admitted and keeps it until its response is written, so activating another version is atomic
// for requests: those in flight finish on the model they started with, every later one gets the
// new one, and the old model is freed when its last request finishes.
#include <cstdint>
#include <functional>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "core/predict/fitted_ckme.h"
#include "core/risk/embedding_features.h"
#include "io/model_store.h"
#include "wire/model_ref.h"

namespace drcmpc::service {

struct ServedModel {
  std::string name;
  int version = 0;
  std::shared_ptr<const FittedCkme> fitted;
  std::string key() const { return name + "@" + std::to_string(version); }
};

// Published on drcmpc/model_events whenever the active version of a model changes.
struct ModelEvent {
  std::string event = "activated";
  std::string name;
  int version = 0;
  int previous_version = 0;  // 0: the model had no active version in this service
  std::string time;          // ISO-8601 UTC
};

class ModelRegistry {
 public:
  using EventSink = std::function<void(const ModelEvent&)>;

  ModelRegistry(ModelStore& store, EmbeddingFeatureOptions features);

  // Serves the store's active version of every model (start-up).
  void loadAll();
  // The active model of that name, or nullptr when the store has none.
  std::shared_ptr<const ServedModel> active(const std::string& name) const;
  // The model a request names. Throws StoreError (NotFound for an unknown name or version).
  std::shared_ptr<const ServedModel> resolve(const wire::ModelRef& ref);
  // Makes version the active one, in the store and for requests; returns the previous version.
  // The new model is loaded before anything changes, so a bad version changes nothing.
  int activate(const std::string& name, int version);
  // After a publish (training): serve the store's active version of name now.
  void refresh(const std::string& name);
  std::map<std::string, int> activeVersions() const;
  void setEventSink(EventSink sink);

 private:
  std::shared_ptr<const ServedModel> loadVersion(const std::string& name, int version) const;
  void swapIn(std::shared_ptr<const ServedModel> m);

  ModelStore& store_;
  EmbeddingFeatureOptions features_;
  mutable std::mutex mutex_;     // guards the maps below and the sink
  std::mutex activation_mutex_;  // one activation at a time, store and memory in step
  std::map<std::string, std::shared_ptr<const ServedModel>> active_;
  // Recently named non-active versions, most recent first (a few are kept loaded).
  std::list<std::shared_ptr<const ServedModel>> pinned_;
  EventSink sink_;
};

}  // namespace drcmpc::service
