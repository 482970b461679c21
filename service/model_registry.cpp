#include "service/model_registry.h"

#include "service/iso_time.h"

namespace drcmpc::service {

namespace {
constexpr std::size_t kPinnedVersions = 4;
}

ModelRegistry::ModelRegistry(ModelStore& store, EmbeddingFeatureOptions features)
    : store_(store), features_(features) {}

std::shared_ptr<const ServedModel> ModelRegistry::loadVersion(const std::string& name,
                                                              int version) const {
  CkmeModel m = store_.load(name, version);
  // The response's model name and version come from the CKME model: make them the store's.
  m.name = name;
  m.version = version;
  auto served = std::make_shared<ServedModel>();
  served->name = name;
  served->version = version;
  served->fitted = std::make_shared<const FittedCkme>(std::move(m), features_);
  return served;
}

void ModelRegistry::loadAll() {
  for (const std::string& name : store_.names()) refresh(name);
}

std::shared_ptr<const ServedModel> ModelRegistry::active(const std::string& name) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = active_.find(name);
  return it == active_.end() ? nullptr : it->second;
}

std::shared_ptr<const ServedModel> ModelRegistry::resolve(const wire::ModelRef& ref) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = active_.find(ref.name);
    if (it != active_.end() && (!ref.version || *ref.version == it->second->version))
      return it->second;
    if (!ref.version)
      throw StoreError(StoreError::Kind::NotFound, "model", "no model '" + ref.name + "'");
    for (auto p = pinned_.begin(); p != pinned_.end(); ++p)
      if ((*p)->name == ref.name && (*p)->version == *ref.version) {
        pinned_.splice(pinned_.begin(), pinned_, p);
        return pinned_.front();
      }
  }
  if (!store_.has(ref.name))
    throw StoreError(StoreError::Kind::NotFound, "model", "no model '" + ref.name + "'");
  // Loaded outside the lock: a slow load must not stall requests for other models. Two requests
  // for the same new version may both load it; the second simply replaces the first.
  auto served = loadVersion(ref.name, *ref.version);
  std::lock_guard<std::mutex> lock(mutex_);
  pinned_.push_front(served);
  if (pinned_.size() > kPinnedVersions) pinned_.pop_back();
  return served;
}

void ModelRegistry::swapIn(std::shared_ptr<const ServedModel> m) {
  ModelEvent event;
  EventSink sink;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto& slot = active_[m->name];
    event.previous_version = slot ? slot->version : 0;
    if (slot && slot->version == m->version) return;
    slot = m;
    sink = sink_;
  }
  event.name = m->name;
  event.version = m->version;
  event.time = isoTimeNow();
  if (sink) sink(event);
}

int ModelRegistry::activate(const std::string& name, int version) {
  std::lock_guard<std::mutex> one_at_a_time(activation_mutex_);
  auto served = loadVersion(name, version);  // throws before anything changes
  auto previous = active(name);
  store_.activate(name, version);
  swapIn(served);
  return previous ? previous->version : 0;
}

void ModelRegistry::refresh(const std::string& name) {
  std::lock_guard<std::mutex> one_at_a_time(activation_mutex_);
  const int version = store_.activeVersion(name);
  if (auto current = active(name); current && current->version == version) return;
  swapIn(loadVersion(name, version));
}

std::map<std::string, int> ModelRegistry::activeVersions() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::map<std::string, int> out;
  for (const auto& [name, m] : active_) out[name] = m->version;
  return out;
}

void ModelRegistry::setEventSink(EventSink sink) {
  std::lock_guard<std::mutex> lock(mutex_);
  sink_ = std::move(sink);
}

}  // namespace drcmpc::service
