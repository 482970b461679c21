#include "io/model_store.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <sstream>

#include "io/model_json.h"

namespace drcmpc {
namespace fs = std::filesystem;
namespace {

// publish() picks max + 1; two publishers in one process must not pick the same number.
std::mutex& publishMutex() {
  static std::mutex m;
  return m;
}

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw StoreError(StoreError::Kind::Io, "path", "cannot read '" + p.string() + "'");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string versionFile(int v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "v%06d.json", v);
  return buf;
}

}  // namespace

ModelStore::ModelStore(fs::path root) : root_(std::move(root)) {
  std::error_code ec;
  fs::create_directories(root_, ec);
  if (ec)
    throw StoreError(StoreError::Kind::Io, "store",
                     "cannot create '" + root_.string() + "': " + ec.message());
}

void ModelStore::validateName(const std::string& name) {
  const bool ok = !name.empty() && name.size() <= 64 && name[0] != '.' &&
                  std::all_of(name.begin(), name.end(), [](char c) {
                    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                           (c >= '0' && c <= '9') || c == '_' || c == '-' || c == '.';
                  });
  if (!ok)
    throw StoreError(StoreError::Kind::Invalid, "name",
                     "model name '" + name +
                         "' must be 1-64 of [A-Za-z0-9_.-], not starting "
                         "with '.'");
}

fs::path ModelStore::dir(const std::string& name) const {
  validateName(name);
  return root_ / name;
}

fs::path ModelStore::modelPath(const std::string& name, int version) const {
  return dir(name) / versionFile(version);
}

std::vector<std::string> ModelStore::names() const {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(root_, ec))
    if (e.is_directory() && fs::exists(e.path() / "ACTIVE")) out.push_back(e.path().filename());
  std::sort(out.begin(), out.end());
  return out;
}

bool ModelStore::has(const std::string& name) const {
  try {
    return fs::exists(dir(name) / "ACTIVE");
  } catch (const StoreError&) {
    return false;
  }
}

std::vector<ModelVersion> ModelStore::versions(const std::string& name) const {
  if (!has(name)) throw StoreError(StoreError::Kind::NotFound, "name", "no model '" + name + "'");
  const int active = activeVersion(name);
  std::vector<ModelVersion> out;
  for (const auto& e : fs::directory_iterator(dir(name))) {
    const std::string f = e.path().filename();
    int v = 0;
    char tail[8] = {0};
    if (f.size() == 12 && std::sscanf(f.c_str(), "v%6d.%4s", &v, tail) == 2 &&
        std::string(tail) == "json")
      out.push_back(
          {v, v == active, e.path().string(), static_cast<std::int64_t>(fs::file_size(e.path()))});
  }
  std::sort(out.begin(), out.end(), [](auto& a, auto& b) { return a.version < b.version; });
  return out;
}

int ModelStore::activeVersion(const std::string& name) const {
  if (!has(name)) throw StoreError(StoreError::Kind::NotFound, "name", "no model '" + name + "'");
  try {
    return std::stoi(readText(dir(name) / "ACTIVE"));
  } catch (const std::logic_error&) {
    throw StoreError(StoreError::Kind::Io, "name", "the ACTIVE pointer of '" + name + "' is bad");
  }
}

int ModelStore::resolve(const std::string& name, std::optional<int> version) const {
  const int v = version ? *version : activeVersion(name);
  if (!fs::exists(modelPath(name, v)))
    throw StoreError(StoreError::Kind::NotFound, "version",
                     "model '" + name + "' has no version " + std::to_string(v));
  return v;
}

CkmeModel ModelStore::load(const std::string& name, std::optional<int> version) const {
  const int v = resolve(name, version);
  CkmeModel m = loadModelFile(modelPath(name, v).string());
  m.name = name;
  m.version = v;
  return m;
}

std::string ModelStore::readModelText(const std::string& name, std::optional<int> version) const {
  return readText(modelPath(name, resolve(name, version)));
}

std::string ModelStore::readData(const std::string& name, int version) const {
  const fs::path p = dir(name) / (versionFile(resolve(name, version)).substr(0, 7) + ".data.jsonl");
  return fs::exists(p) ? readText(p) : std::string();
}

int ModelStore::publish(const std::string& name, const CkmeModel& model,
                        const std::string& data_jsonl, bool activate) {
  std::lock_guard<std::mutex> lock(publishMutex());
  fs::create_directories(dir(name));
  int next = 1;
  for (const auto& e : fs::directory_iterator(dir(name))) {
    int v = 0;
    if (std::sscanf(e.path().filename().c_str(), "v%6d", &v) == 1) next = std::max(next, v + 1);
  }
  CkmeModel m = model;
  m.name = name;
  m.version = next;
  if (!data_jsonl.empty())
    writeFileAtomically((dir(name) / (versionFile(next).substr(0, 7) + ".data.jsonl")).string(),
                        data_jsonl);
  saveModelFile(m, modelPath(name, next).string());
  if (activate || !fs::exists(dir(name) / "ACTIVE"))
    writeFileAtomically((dir(name) / "ACTIVE").string(), std::to_string(next) + "\n");
  return next;
}

void ModelStore::activate(const std::string& name, int version) {
  resolve(name, version);
  writeFileAtomically((dir(name) / "ACTIVE").string(), std::to_string(version) + "\n");
}

}  // namespace drcmpc
