#include "study/study_manifest.h"

#include "io/json_read.h"
#include "study/study_config_json.h"

namespace drcmpc {

using nlohmann::json;
namespace fs = std::filesystem;

json studyManifest(const StudyConfig& c, const StudyModels& m) {
  json model = nullptr;
  if (m.main)
    model = {{"name", m.main->name},
             {"version", m.main->version},
             {"digest", m.main->digest},
             {"n_s", m.main->n_s}};
  json ns = json::array();
  for (const auto& [n, sm] : m.by_ns) ns.push_back({{"n_s", n}, {"digest", sm.digest}});
  json out = {
      {"format", kManifestFormat}, {"study", toJson(c)}, {"model", model}, {"ns_models", ns}};
  // Only with a dial model, so that a study without one keeps the manifest it always had.
  if (!m.by_label.empty()) {
    json dial = json::array();
    for (const auto& [label, sm] : m.by_label)
      dial.push_back({{"label", label}, {"digest", sm.digest}, {"n_s", sm.n_s}});
    out["dial_models"] = dial;
  }
  return out;
}

json manifestIdentity(const json& manifest) {
  json id = manifest;
  if (id.contains("study") && id["study"].is_object()) {
    id["study"].erase("model");
    // Dial models are known by their digests (dial_models), not by where they were read from.
    if (id["study"].contains("dial") && id["study"]["dial"].contains("models"))
      for (json& m : id["study"]["dial"]["models"]) {
        m.erase("file");
        m.erase("store");
        m.erase("name");
      }
    id["study"].erase("description");
    if (id["study"].contains("scenarios") && id["study"]["scenarios"].is_array())
      for (json& s : id["study"]["scenarios"]) s.erase("source");
  }
  return id;
}

std::string firstDifference(const json& a, const json& b, const std::string& prefix) {
  if (a == b) return "";
  if (a.is_object() && b.is_object()) {
    for (auto it = a.begin(); it != a.end(); ++it) {
      const std::string f = json_read::join(prefix, it.key());
      if (!b.contains(it.key())) return f;
      const std::string d = firstDifference(*it, b[it.key()], f);
      if (!d.empty()) return d;
    }
    for (auto it = b.begin(); it != b.end(); ++it)
      if (!a.contains(it.key())) return json_read::join(prefix, it.key());
  }
  if (a.is_array() && b.is_array() && a.size() == b.size()) {
    for (size_t k = 0; k < a.size(); ++k) {
      const std::string d = firstDifference(a[k], b[k], prefix + "[" + std::to_string(k) + "]");
      if (!d.empty()) return d;
    }
  }
  return prefix.empty() ? "(top level)" : prefix;
}

std::optional<json> readManifest(const fs::path& dir) {
  const fs::path file = dir / "study.json";
  std::error_code ec;
  if (!fs::exists(file, ec)) return std::nullopt;
  json j = json_read::parseFile(file.string());
  if (!j.is_object() || j.value("format", "") != kManifestFormat || !j.contains("study"))
    throw FieldError("study.json", "'" + file.string() + "' is not a study manifest (format " +
                                       kManifestFormat + ")");
  return j;
}

StudyConfig configFromManifest(const json& manifest) {
  json study = manifest.at("study");
  // The model is known by its digest; the reference need not resolve any more.
  study.erase("model");
  StudyConfig c = [&] {
    try {
      json s = study;
      // validate() insists on a model for cmpc/drcmpc: keep the requirement satisfied.
      s["model"] = {{"fixture", json::object()}};
      return studyConfigFromJson(s, fs::path("."));
    } catch (const FieldError& e) {
      throw FieldError("study.json:study." + e.field(), e.what());
    }
  }();
  c.model = ModelReference{};
  return c;
}

std::optional<int> manifestModelNs(const json& manifest) {
  if (!manifest.contains("model") || !manifest["model"].is_object()) return std::nullopt;
  return manifest["model"].value("n_s", 0);
}

}  // namespace drcmpc
