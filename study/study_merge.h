#pragma once
// drcmpc study merge OUT DIR...: combines shard directories of one study. Every DIR must hold
// the same study (equal manifest identities, study/study_manifest.h); OUT may be new, or hold
// that study already (then runs it lacks are added). Each run present in some DIR (its row,
// and its log unless it failed) is copied to OUT; a run that succeeded somewhere wins over a
// failure elsewhere. summary.* and mmd.csv are then rebuilt from OUT's rows, so a merge of
// shards that cover the study gives the same files as the unsharded study.
#include <filesystem>
#include <string>
#include <vector>

namespace drcmpc {

struct MergeResult {
  int study_runs = 0;
  int present = 0;                   // runs in OUT after the merge
  int copied = 0;                    // runs copied now
  int failed = 0;                    // rows of failed runs in OUT
  std::vector<std::string> missing;  // keys no DIR had
  bool complete() const { return missing.empty(); }
};

// Throws FieldError naming the directory ("DIR[2]: ...") when a DIR is not a study directory or
// holds another study.
MergeResult mergeStudies(const std::filesystem::path& out,
                         const std::vector<std::filesystem::path>& dirs);

}  // namespace drcmpc
