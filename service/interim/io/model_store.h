#pragma once
// INTERIM stand-in for io/model_store.h (branch `store`), with exactly that branch's API so that
// the service compiles and its tests run before the store lands. service/CMakeLists.txt uses it
// only while io/model_store.cpp does not exist; delete this folder once the store is merged.
//
// Layout: ROOT/NAME/v000001.json (model file), ROOT/NAME/v000001.data.jsonl (its training data,
// may be absent), ROOT/NAME/ACTIVE (the active version number). Every file is written
// atomically (temporary file, fsync, rename), the model before the ACTIVE pointer, so a crash
// at any point leaves the previous active version in place.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/predict/ckme_model.h"

namespace drcmpc {

struct ModelVersion {
  int version = 0;
  bool active = false;
  std::string path;
  std::int64_t size_bytes = 0;
};

class StoreError : public std::runtime_error {
 public:
  enum class Kind { NotFound, Invalid, Io };
  StoreError(Kind kind, std::string field, const std::string& message)
      : std::runtime_error(message), kind_(kind), field_(std::move(field)) {}
  Kind kind() const { return kind_; }
  const std::string& field() const { return field_; }

 private:
  Kind kind_;
  std::string field_;
};

class ModelStore {
 public:
  explicit ModelStore(std::filesystem::path root);
  // Names are [A-Za-z0-9_.-], 1..64 characters, not starting with '.' (StoreError Invalid).
  static void validateName(const std::string& name);

  std::vector<std::string> names() const;
  bool has(const std::string& name) const;
  std::vector<ModelVersion> versions(const std::string& name) const;
  int activeVersion(const std::string& name) const;
  CkmeModel load(const std::string& name, std::optional<int> version = std::nullopt) const;
  std::string readModelText(const std::string& name,
                            std::optional<int> version = std::nullopt) const;
  std::string readData(const std::string& name, int version) const;
  int publish(const std::string& name, const CkmeModel& model, const std::string& data_jsonl = "",
              bool activate = true);
  void activate(const std::string& name, int version);

 private:
  std::filesystem::path dir(const std::string& name) const;
  std::filesystem::path modelPath(const std::string& name, int version) const;
  int resolve(const std::string& name, std::optional<int> version) const;

  std::filesystem::path root_;
};

}  // namespace drcmpc
