#include "study/study_merge.h"

#include <fstream>
#include <map>
#include <sstream>

#include "io/atomic_file.h"
#include "io/json_field_error.h"
#include "study/run_plan.h"
#include "study/study_manifest.h"
#include "study/study_outputs.h"

namespace drcmpc {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string readWholeFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw FieldError("file", "cannot read '" + p.string() + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

MergeResult mergeStudies(const fs::path& out, const std::vector<fs::path>& dirs) {
  if (dirs.empty()) throw FieldError("DIR", "merge needs at least one study directory");
  std::optional<json> manifest;
  for (size_t d = 0; d < dirs.size(); ++d) {
    const std::string f = "DIR[" + std::to_string(d) + "]";
    std::optional<json> m;
    try {
      m = readManifest(dirs[d]);
    } catch (const FieldError& e) {
      throw FieldError(f, e.what());
    }
    if (!m) throw FieldError(f, "'" + dirs[d].string() + "' holds no study.json");
    if (manifest) {
      const std::string diff = firstDifference(manifestIdentity(*manifest), manifestIdentity(*m));
      if (!diff.empty())
        throw FieldError(f, "'" + dirs[d].string() + "' holds a different study than '" +
                                dirs[0].string() + "' (first difference: " + diff + ")");
    } else {
      manifest = m;
    }
  }
  std::optional<json> existing = readManifest(out);
  if (existing) {
    const std::string diff =
        firstDifference(manifestIdentity(*existing), manifestIdentity(*manifest));
    if (!diff.empty())
      throw FieldError(
          "OUT", "'" + out.string() + "' holds a different study (first difference: " + diff + ")");
  }
  const StudyConfig config = configFromManifest(*manifest);
  const std::vector<RunSpec> all = enumerateRuns(config);

  fs::create_directories(out / "runs");
  fs::create_directories(out / "rows");
  if (!existing) writeFileAtomically((out / "study.json").string(), manifest->dump(1) + "\n");

  MergeResult result;
  result.study_runs = static_cast<int>(all.size());
  std::map<std::string, bool> have;  // key -> succeeded
  for (const RunRow& r : readRows(out, all)) have[r.key] = !r.failed;
  for (const fs::path& dir : dirs) {
    if (fs::equivalent(dir, out)) continue;
    for (const RunRow& r : readRows(dir, all)) {
      auto it = have.find(r.key);
      if (it != have.end() && (it->second || r.failed)) continue;
      if (!r.failed)
        writeFileAtomically(runLogPath(out, r.key).string(), readWholeFile(runLogPath(dir, r.key)));
      writeFileAtomically(runRowPath(out, r.key).string(), readWholeFile(runRowPath(dir, r.key)));
      have[r.key] = !r.failed;
      ++result.copied;
    }
  }
  const std::vector<RunRow> present = readRows(out, all);
  result.present = static_cast<int>(present.size());
  for (const RunRow& r : present) result.failed += r.failed;
  for (const RunSpec& s : all)
    if (!have.count(s.key)) result.missing.push_back(s.key);
  writeStudyOutputs(out, config, present, result.complete());
  return result;
}

}  // namespace drcmpc
