#include "io/model_store.h"
#include "io/json_read.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <climits>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string_view>

#include "io/atomic_file.h"
#include "io/model_json.h"

namespace drcmpc {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Kind = StoreError::Kind;

constexpr std::string_view kModelSuffix = ".json";
constexpr std::string_view kDataSuffix = ".data.jsonl";
constexpr const char* kActiveFile = "ACTIVE";
constexpr const char* kLockFile = ".lock";
constexpr size_t kMaxNameLength = 64;

// Built by appending: GCC 12's -Wrestrict misfires on "'" + std::string (GCC bug 105329).
std::string quoted(const fs::path& p) {
  std::string q = "'";
  q += p.string();
  q += "'";
  return q;
}

// "v000042": six digits keep directory listings in version order up to 999999; later versions
// simply grow a digit.
std::string versionStem(int version) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "v%06d", version);
  return buf;
}

// The version a file name stands for ("v000042" + suffix), if it is one the store wrote.
std::optional<int> versionOf(std::string_view filename, std::string_view suffix) {
  if (filename.size() <= suffix.size() + 1 || filename.front() != 'v' ||
      filename.substr(filename.size() - suffix.size()) != suffix)
    return std::nullopt;
  const std::string_view digits = filename.substr(1, filename.size() - 1 - suffix.size());
  int version = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), version);
  if (ec != std::errc() || end != digits.data() + digits.size() || version < 1) return std::nullopt;
  // Only the canonical spelling: "v0000042.json" or "v+00042.json" is someone else's file.
  if (versionStem(version) != std::string("v") + std::string(digits)) return std::nullopt;
  return version;
}

fs::path modelFile(const fs::path& dir, int version) {
  return dir / (versionStem(version) + std::string(kModelSuffix));
}
fs::path dataFile(const fs::path& dir, int version) {
  return dir / (versionStem(version) + std::string(kDataSuffix));
}

bool isFile(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

// Calls f(filename, path) for each regular file in dir; a missing dir has none.
template <class F>
void forEachFile(const fs::path& dir, const std::string& field, F&& f) {
  std::error_code ec;
  fs::directory_iterator it(dir, ec);
  if (ec == std::errc::no_such_file_or_directory) return;
  for (; !ec && it != fs::directory_iterator(); it.increment(ec)) {
    std::error_code type_ec;
    if (it->is_regular_file(type_ec)) f(it->path().filename().string(), it->path());
  }
  if (ec) throw StoreError(Kind::Io, field, "cannot list " + quoted(dir) + ": " + ec.message());
}

std::vector<int> listVersions(const fs::path& dir) {
  std::vector<int> versions;
  forEachFile(dir, "name", [&](const std::string& filename, const fs::path&) {
    if (auto v = versionOf(filename, kModelSuffix)) versions.push_back(*v);
  });
  std::sort(versions.begin(), versions.end());
  return versions;
}

std::string readText(const fs::path& file, const std::string& field) {
  std::ifstream in(file, std::ios::binary);
  if (!in)
    throw StoreError(Kind::Io, field, "cannot open " + quoted(file) + ": " + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw StoreError(Kind::Io, field, "cannot read " + quoted(file));
  return text.str();
}

// The message of a "field: message" exception without its field.
std::string messageAfterField(const std::string& what, const std::string& field) {
  const std::string prefix = field + ": ";
  return what.rfind(prefix, 0) == 0 ? what.substr(prefix.size()) : what;
}

CkmeModel parseModel(const std::string& text, const fs::path& file) {
  json j;
  try {
    j = json_read::parseStrict(text);
  } catch (const json::exception& e) {
    throw StoreError(Kind::Invalid, "model",
                     "is not valid JSON in " + quoted(file) + " (" + e.what() + ")");
  } catch (const FieldError& e) {
    throw StoreError(Kind::Invalid, "model", "in " + quoted(file) + ": " + e.what());
  }
  try {
    return modelFromJson(j);
  } catch (const FieldError& e) {
    throw StoreError(Kind::Invalid, e.field(),
                     messageAfterField(e.what(), e.field()) + " (in " + quoted(file) + ")");
  } catch (const json::exception& e) {
    throw StoreError(Kind::Invalid, "model", std::string(e.what()) + " (in " + quoted(file) + ")");
  }
}

void checkModel(const CkmeModel& m) {
  try {
    m.validate();
  } catch (const std::invalid_argument& e) {
    // validate() says "field: why"; keep the field so that the caller can point at it.
    const std::string what = e.what();
    const size_t colon = what.find(": ");
    if (colon == std::string::npos) throw StoreError(Kind::Invalid, "model", what);
    throw StoreError(Kind::Invalid, what.substr(0, colon), what.substr(colon + 2));
  }
}

// JSON Lines: every line that is not blank holds one JSON value.
void checkDataJsonl(const std::string& data) {
  size_t line_start = 0;
  for (int line = 1; line_start < data.size(); ++line) {
    size_t line_end = data.find('\n', line_start);
    if (line_end == std::string::npos) line_end = data.size();
    const std::string_view text(data.data() + line_start, line_end - line_start);
    if (text.find_first_not_of(" \t\r") != std::string_view::npos && !json::accept(text)) {
      std::string why;
      try {
        [[maybe_unused]] const json value = json::parse(text);
      } catch (const json::exception& e) {
        why = std::string(" (") + e.what() + ")";
      }
      throw StoreError(Kind::Invalid, "data_jsonl",
                       "line " + std::to_string(line) + " is not a JSON value" + why);
    }
    line_start = line_end + 1;
  }
}

// Turns the file-system failures of a write into StoreError Io naming what was being written.
template <class F>
void asStoreIo(const std::string& field, F&& f) {
  try {
    f();
  } catch (const AtomicWriteError& e) {
    throw StoreError(Kind::Io, field, e.what());
  } catch (const fs::filesystem_error& e) {
    throw StoreError(Kind::Io, field, e.what());
  }
}

// An exclusive flock(2) on ROOT/NAME/.lock for the life of the object. flock, unlike a lock file
// that exists or not, is released by the kernel when its holder dies, so a killed publisher never
// blocks the next one; and each lock opens its own file description, so threads of one process
// exclude each other too.
class PublishLock {
 public:
  explicit PublishLock(const fs::path& dir) {
    const fs::path path = dir / kLockFile;
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0)
      throw StoreError(Kind::Io, "lock",
                       "cannot open " + quoted(path) + ": " + std::strerror(errno));
    while (::flock(fd_, LOCK_EX) != 0) {
      if (errno == EINTR) continue;
      const std::string message = "cannot lock " + quoted(path) + ": " + std::strerror(errno);
      ::close(fd_);
      throw StoreError(Kind::Io, "lock", message);
    }
  }
  ~PublishLock() { ::close(fd_); }  // releases the flock
  PublishLock(const PublishLock&) = delete;
  PublishLock& operator=(const PublishLock&) = delete;

 private:
  int fd_ = -1;
};

// Under the lock, so no live writer owns them: temporaries of crashed writes, and data files whose
// model file never appeared (they would otherwise be taken for the data of the next version that
// reuses their number).
void removeLeftovers(const fs::path& dir) {
  std::vector<fs::path> leftovers;
  forEachFile(dir, "name", [&](const std::string& filename, const fs::path& path) {
    if (isAtomicTemporary(filename)) leftovers.push_back(path);
    if (auto v = versionOf(filename, kDataSuffix); v && !isFile(modelFile(dir, *v)))
      leftovers.push_back(path);
  });
  if (leftovers.empty()) return;
  for (const fs::path& p : leftovers) {
    std::error_code ec;
    fs::remove(p, ec);
    if (ec)
      throw StoreError(Kind::Io, "name",
                       "cannot remove leftover " + quoted(p) + ": " + ec.message());
  }
  asStoreIo("name", [&] { fsyncDirectory(dir); });
}

std::optional<int> parseActive(const std::string& text) {
  const size_t first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return std::nullopt;
  const size_t last = text.find_last_not_of(" \t\r\n");
  int version = 0;
  const char* begin = text.data() + first;
  const char* end = text.data() + last + 1;
  const auto [stop, ec] = std::from_chars(begin, end, version);
  if (ec != std::errc() || stop != end || version < 1) return std::nullopt;
  return version;
}

// For messages: a short, single-line rendering of whatever ACTIVE holds.
std::string shown(const std::string& text) {
  const size_t first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return "";
  const size_t last = text.find_last_not_of(" \t\r\n");
  std::string s = text.substr(first, std::min<size_t>(last + 1 - first, 32));
  std::replace_if(
      s.begin(), s.end(), [](char c) { return c == '\n' || c == '\r'; }, ' ');
  return s + (last + 1 - first > 32 ? "..." : "");
}

// "" when the name is acceptable, otherwise why not.
std::string nameProblem(const std::string& name) {
  if (name.empty() || name.size() > kMaxNameLength)
    return "must have 1 to " + std::to_string(kMaxNameLength) + " characters, has " +
           std::to_string(name.size());
  if (name.front() == '.') return "must not start with '.' (got '" + name + "')";
  for (char c : name) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '.' || c == '-';
    if (!ok) return "may hold only A-Z a-z 0-9 _ . - (got '" + name + "')";
  }
  return "";
}

// The NotFound messages.
std::string noModel(const fs::path& root, const std::string& name) {
  return "no model named '" + name + "' in " + quoted(root);
}
std::string noVersion(const fs::path& root, const std::string& name, int version) {
  const std::vector<int> numbers = listVersions(root / name);
  return "model '" + name + "' has no version " + std::to_string(version) + " (its latest is " +
         std::to_string(numbers.empty() ? 0 : numbers.back()) + ")";
}

}  // namespace

StoreError::StoreError(Kind kind, std::string field, const std::string& message)
    : std::runtime_error(field + ": " + message), kind_(kind), field_(std::move(field)) {}

const char* toString(StoreError::Kind kind) {
  switch (kind) {
    case StoreError::Kind::NotFound:
      return "not_found";
    case StoreError::Kind::Invalid:
      return "invalid";
    case StoreError::Kind::Io:
      return "io";
  }
  return "unknown";
}

ModelStore::ModelStore(std::filesystem::path root) : root_(std::move(root)) {
  std::error_code ec;
  fs::create_directories(root_, ec);
  if (ec)
    throw StoreError(Kind::Io, "root", "cannot create " + quoted(root_) + ": " + ec.message());
  if (!fs::is_directory(root_, ec))
    throw StoreError(Kind::Io, "root", quoted(root_) + " is not a directory");
}

void ModelStore::validateName(const std::string& name) {
  if (std::string problem = nameProblem(name); !problem.empty())
    throw StoreError(Kind::Invalid, "name", problem);
}

std::vector<std::string> ModelStore::names() const {
  std::vector<std::string> out;
  std::error_code ec;
  fs::directory_iterator it(root_, ec);
  for (; !ec && it != fs::directory_iterator(); it.increment(ec)) {
    const std::string name = it->path().filename().string();
    std::error_code type_ec;
    if (nameProblem(name).empty() && it->is_directory(type_ec) && !listVersions(it->path()).empty())
      out.push_back(name);
  }
  if (ec) throw StoreError(Kind::Io, "root", "cannot list " + quoted(root_) + ": " + ec.message());
  std::sort(out.begin(), out.end());
  return out;
}

bool ModelStore::has(const std::string& name) const {
  validateName(name);
  return !listVersions(modelDir(name)).empty();
}

std::vector<ModelVersion> ModelStore::versions(const std::string& name) const {
  validateName(name);
  const fs::path dir = modelDir(name);
  const std::vector<int> numbers = listVersions(dir);
  if (numbers.empty()) throw StoreError(Kind::NotFound, "name", noModel(root_, name));
  std::optional<int> active;
  try {
    active = activeState(name).version;
  } catch (const StoreError&) {
    // Every version is broken and ACTIVE too: still list them, none active, so that they can be
    // inspected and replaced.
  }
  std::vector<ModelVersion> out;
  for (int v : numbers) {
    ModelVersion mv;
    mv.version = v;
    mv.active = active == v;
    mv.path = modelFile(dir, v).string();
    std::error_code ec;
    const auto size = fs::file_size(mv.path, ec);
    mv.size_bytes = ec ? 0 : static_cast<std::int64_t>(size);
    if (const fs::path data = dataFile(dir, v); isFile(data)) {
      mv.data_path = data.string();
      const auto data_size = fs::file_size(data, ec);
      mv.data_size_bytes = ec ? 0 : static_cast<std::int64_t>(data_size);
    }
    out.push_back(std::move(mv));
  }
  return out;
}

int ModelStore::activeVersion(const std::string& name) const { return activeState(name).version; }

ActiveState ModelStore::activeState(const std::string& name) const {
  validateName(name);
  const fs::path dir = modelDir(name);
  const fs::path pointer = dir / kActiveFile;
  std::string problem;
  std::ifstream in(pointer, std::ios::binary);
  if (!in) {
    problem = quoted(pointer) + (isFile(pointer) ? " cannot be read" : " is missing");
  } else {
    std::ostringstream text;
    text << in.rdbuf();
    const std::optional<int> v = parseActive(text.str());
    if (!v)
      problem = quoted(pointer) + " holds '" + shown(text.str()) + "', not a version number";
    else if (!isFile(modelFile(dir, *v)))
      problem = quoted(pointer) + " names version " + std::to_string(*v) + ", which does not exist";
    else
      return ActiveState{*v, true, ""};
  }
  const std::vector<int> numbers = listVersions(dir);
  if (numbers.empty()) throw StoreError(Kind::NotFound, "name", noModel(root_, name));
  std::string highest_error;
  for (auto v = numbers.rbegin(); v != numbers.rend(); ++v) {
    try {
      const fs::path file = modelFile(dir, *v);
      parseModel(readText(file, "model"), file);
      return ActiveState{
          *v, false,
          problem + "; using version " + std::to_string(*v) + ", the highest that loads"};
    } catch (const StoreError& e) {
      if (highest_error.empty()) highest_error = e.what();
    }
  }
  throw StoreError(
      Kind::Invalid, "ACTIVE",
      problem + ", and no version of '" + name + "' loads (the highest: " + highest_error + ")");
}

int ModelStore::resolveVersion(const std::string& name, std::optional<int> version) const {
  validateName(name);
  if (!version) return activeVersion(name);
  if (*version >= 1 && isFile(modelFile(modelDir(name), *version))) return *version;
  if (listVersions(modelDir(name)).empty())
    throw StoreError(Kind::NotFound, "name", noModel(root_, name));
  throw StoreError(Kind::NotFound, "version", noVersion(root_, name, *version));
}

CkmeModel ModelStore::load(const std::string& name, std::optional<int> version) const {
  const int v = resolveVersion(name, version);
  const fs::path file = modelFile(modelDir(name), v);
  CkmeModel m = parseModel(readText(file, "model"), file);
  m.name = name;
  m.version = v;
  return m;
}

std::string ModelStore::readModelText(const std::string& name, std::optional<int> version) const {
  const int v = resolveVersion(name, version);
  return readText(modelFile(modelDir(name), v), "model");
}

std::string ModelStore::readData(const std::string& name, int version) const {
  const int v = resolveVersion(name, version);
  const fs::path data = dataFile(modelDir(name), v);
  return isFile(data) ? readText(data, "data_jsonl") : std::string();
}

int ModelStore::publish(const std::string& name, const CkmeModel& model,
                        const std::string& data_jsonl, bool activate) {
  // Everything that can be checked is checked before the first byte is written.
  validateName(name);
  CkmeModel m = model;
  m.name = name;
  checkModel(m);
  checkDataJsonl(data_jsonl);
  json j;
  try {
    j = toJson(m);
  } catch (const json::exception& e) {
    throw StoreError(Kind::Invalid, "metadata",
                     std::string("is not valid JSON (") + e.what() + ")");
  }

  const fs::path dir = modelDir(name);
  std::error_code ec;
  const bool created = fs::create_directory(dir, ec);
  if (ec) throw StoreError(Kind::Io, "name", "cannot create " + quoted(dir) + ": " + ec.message());
  if (!fs::is_directory(dir, ec))
    throw StoreError(Kind::Io, "name", quoted(dir) + " is not a directory");
  if (created) asStoreIo("root", [&] { fsyncDirectory(root_); });

  PublishLock lock(dir);
  removeLeftovers(dir);
  const std::vector<int> existing = listVersions(dir);
  if (!existing.empty() && existing.back() == INT_MAX)
    throw StoreError(Kind::Invalid, "version", "model '" + name + "' has no version number left");
  const int version = existing.empty() ? 1 : existing.back() + 1;
  j["version"] = version;

  if (!data_jsonl.empty())
    asStoreIo("data_jsonl",
              [&] { writeFileAtomically(dataFile(dir, version).string(), data_jsonl); });
  const AtomicWriteHooks hooks{[&] { callHook(PublishStage::TempWritten); },
                               [&] { callHook(PublishStage::Renamed); }};
  asStoreIo("model", [&] {
    writeFileAtomically(modelFile(dir, version).string(), j.dump(1) + "\n", hooks);
  });
  if (activate) writeActive(dir, version);
  return version;
}

void ModelStore::activate(const std::string& name, int version) {
  validateName(name);
  const fs::path dir = modelDir(name);
  if (listVersions(dir).empty()) throw StoreError(Kind::NotFound, "name", noModel(root_, name));
  PublishLock lock(dir);
  const fs::path file = modelFile(dir, version);
  if (version < 1 || !isFile(file))
    throw StoreError(Kind::NotFound, "version", noVersion(root_, name, version));
  parseModel(readText(file, "model"), file);  // never point ACTIVE at a file that does not load
  removeLeftovers(dir);
  writeActive(dir, version);
}

void ModelStore::setPublishHook(std::function<void(PublishStage)> hook) { hook_ = std::move(hook); }

void ModelStore::callHook(PublishStage stage) const {
  if (hook_) hook_(stage);
}

void ModelStore::writeActive(const std::filesystem::path& dir, int version) const {
  const AtomicWriteHooks hooks{[&] { callHook(PublishStage::ActiveTempWritten); },
                               [&] { callHook(PublishStage::Activated); }};
  asStoreIo(kActiveFile, [&] {
    writeFileAtomically((dir / kActiveFile).string(), std::to_string(version) + "\n", hooks);
  });
}

}  // namespace drcmpc
