#pragma once
// The versioned CKME model store (docs/model-format.md, "Model store"): a directory of named
// models, each with numbered versions and an active version.
//
//   ROOT/NAME/v000001.json        model file (docs/model-format.md), never modified once published
//   ROOT/NAME/v000001.data.jsonl  optional training data of that version, written before it
//   ROOT/NAME/ACTIVE              the active version number + "\n"
//   ROOT/NAME/.lock               flock(2) target that serialises publishers
//
// Publishing writes each file atomically (temporary, fsync, rename, fsync of the directory;
// io/atomic_file.h) and moves ACTIVE last, so a crash at any point leaves the previous active
// version intact and loadable. A crash can leave temporaries ("*.tmp.<pid>.<n>") and a data file
// whose model file never appeared: readers ignore both and the next publish removes them.
//
// ACTIVE rule: when ACTIVE is missing, unreadable, not a version number or names a version that
// does not exist, the active version is the highest version whose file loads, and activeState()
// says what was wrong. A version that ACTIVE names but that does not load is an error on load(),
// not a reason to fall back: serving an older model silently would hide the damage.
//
// Concurrency: any number of threads and processes may use stores over the same root at once (one
// ModelStore shared by threads, or one each: the object holds only the root and the test hook).
// Publishers and activate() hold an exclusive flock on ROOT/NAME/.lock (local file systems);
// readers take no lock, since every file they read appears whole by rename, so a load never waits
// for a publish.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/predict/ckme_model.h"

namespace drcmpc {

struct ModelVersion {
  int version = 0;
  bool active = false;
  std::string path;  // the model file
  std::int64_t size_bytes = 0;
  std::string data_path;  // the training data file, "" when this version has none
  std::int64_t data_size_bytes = 0;
};

// How the active version was found (see the ACTIVE rule above).
struct ActiveState {
  int version = 0;
  bool from_pointer = false;  // ACTIVE named it; otherwise the fallback chose it
  std::string problem;        // why ACTIVE was not used, "" when from_pointer
};

class StoreError : public std::runtime_error {
 public:
  // NotFound: no such model or version. Invalid: a bad name, model, data or file (the field says
  // which part). Io: the file system refused (the message names the file and the system error).
  enum class Kind { NotFound, Invalid, Io };
  // what() is "field: message".
  StoreError(Kind kind, std::string field, const std::string& message);
  Kind kind() const { return kind_; }
  // "name", "version", "data_jsonl", "metadata", "ACTIVE", "root", "lock", "model" (a whole model
  // file) or a field of the model file such as "steps[2].Z".
  const std::string& field() const { return field_; }

 private:
  Kind kind_;
  std::string field_;
};

const char* toString(StoreError::Kind kind);

// Test hook points of publish(), in order. TempWritten and Renamed are the model file's, the
// other two ACTIVE's (reached only when the publish activates, and also by activate()).
enum class PublishStage { TempWritten, Renamed, ActiveTempWritten, Activated };

class ModelStore {
 public:
  // Creates root (and its parents) if missing; StoreError Io "root" if it cannot or root is not a
  // directory.
  explicit ModelStore(std::filesystem::path root);
  const std::filesystem::path& root() const { return root_; }

  // [A-Za-z0-9_.-]{1,64}, not starting with '.' (so no "..", no hidden or temporary names);
  // StoreError Invalid "name" otherwise. Every method taking a name checks it first.
  static void validateName(const std::string& name);

  // Sorted; only models with at least one version (a crashed first publish leaves none).
  std::vector<std::string> names() const;
  bool has(const std::string& name) const;
  // Ascending; StoreError NotFound "name" if the model has no version.
  std::vector<ModelVersion> versions(const std::string& name) const;
  // StoreError NotFound "name" if unknown; Invalid "ACTIVE" if ACTIVE is unusable and no version
  // loads either.
  int activeVersion(const std::string& name) const;
  ActiveState activeState(const std::string& name) const;

  // Loads and validates (as loadModelFile does) the given version, by default the active one, and
  // sets model.name and model.version from the store. Errors: NotFound "name" / "version";
  // Invalid with the failing field of the file ("model" when it is not JSON at all), the message
  // naming the file; Io when it cannot be read.
  CkmeModel load(const std::string& name, std::optional<int> version = std::nullopt) const;
  // The model file's text as stored, unvalidated.
  std::string readModelText(const std::string& name,
                            std::optional<int> version = std::nullopt) const;
  // "" if that version has no data file; NotFound if the version does not exist.
  std::string readData(const std::string& name, int version) const;

  // Publishes model as version max + 1 of name and returns that version. Before anything is
  // written: the name is checked, model.validate() must pass and data_jsonl must be JSON Lines
  // (StoreError Invalid naming "name", the model's field, "metadata" or "data_jsonl"). model.name
  // and model.version are replaced by the store's. Then, under the lock: leftovers of crashed
  // publishes are removed, the data file is written if data_jsonl is not empty, then the model
  // file (temporary, fsync, rename, fsync of the directory), then, if activate, ACTIVE the same
  // way.
  int publish(const std::string& name, const CkmeModel& model, const std::string& data_jsonl = "",
              bool activate = true);
  // Makes an existing version active. NotFound "name" / "version" if it does not exist; Invalid
  // with the file's field if it does not load (ACTIVE is then left alone).
  void activate(const std::string& name, int version);

  // Called at each PublishStage of publish() and activate() (a test child process raises SIGKILL
  // there). An exception from the hook aborts the publish after removing its temporary. This is
  // configuration, like the root: set it before the store is shared between threads.
  void setPublishHook(std::function<void(PublishStage)> hook);

 private:
  std::filesystem::path modelDir(const std::string& name) const { return root_ / name; }
  // The version load(), readModelText() and readData() read: the given one (which must exist) or
  // the active one.
  int resolveVersion(const std::string& name, std::optional<int> version) const;
  void callHook(PublishStage stage) const;
  // ACTIVE := version, atomically, with the ActiveTempWritten and Activated hooks; under the lock.
  void writeActive(const std::filesystem::path& dir, int version) const;

  std::filesystem::path root_;
  std::function<void(PublishStage)> hook_;
};

}  // namespace drcmpc
