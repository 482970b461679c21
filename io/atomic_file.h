#pragma once
// Atomic, durable replacement of a file. The contents go to a temporary beside the target (same
// directory, so that rename(2) is atomic), which is fsynced, renamed onto the target, and then the
// directory is fsynced so that the rename itself survives a crash or a power cut. A reader sees
// the old file or the new one, never a torn one; a crash leaves at most a temporary behind, named
// so that isAtomicTemporary() recognises it and a later writer can remove it.
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace drcmpc {

// A failed system call while writing; the message names the file and the system error.
class AtomicWriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Called between the steps of a write, so that tests can kill the process exactly there.
struct AtomicWriteHooks {
  std::function<void()> temp_written;  // temporary written and fsynced, target not yet replaced
  std::function<void()> renamed;       // target replaced and its directory fsynced
};

// Throws AtomicWriteError; the temporary is removed on every failure it sees (a crash is the one
// way to leave it behind). A hook that throws also removes it, and its exception propagates.
void writeFileAtomically(const std::string& path, const std::string& contents);
void writeFileAtomically(const std::string& path, const std::string& contents,
                         const AtomicWriteHooks& hooks);

// True for the names writeFileAtomically gives its temporaries: "<target>.tmp.<pid>.<n>".
bool isAtomicTemporary(std::string_view filename);

// fsync(2) on a directory, so that the entries created or renamed in it are durable.
void fsyncDirectory(const std::filesystem::path& dir);

}  // namespace drcmpc
