#include "io/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstring>

namespace drcmpc {
namespace {

std::string systemError(const std::string& what, const std::string& path) {
  return what + " '" + path + "': " + std::strerror(errno);
}

// The pid keeps processes apart and the counter keeps threads of one process apart, so that two
// writers of the same target never share a temporary.
std::string temporaryFor(const std::string& path) {
  static std::atomic<unsigned long> counter{0};
  return path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
}

// Removes the temporary unless the rename consumed it: every early exit, a throwing hook included,
// leaves no debris.
class TemporaryGuard {
 public:
  explicit TemporaryGuard(std::string path) : path_(std::move(path)) {}
  ~TemporaryGuard() {
    if (!path_.empty()) ::unlink(path_.c_str());
  }
  TemporaryGuard(const TemporaryGuard&) = delete;
  TemporaryGuard& operator=(const TemporaryGuard&) = delete;
  void release() { path_.clear(); }

 private:
  std::string path_;
};

bool allDigits(std::string_view s) {
  if (s.empty()) return false;
  for (char c : s)
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  return true;
}

}  // namespace

void fsyncDirectory(const std::filesystem::path& dir) {
  const std::string d = dir.empty() ? std::string(".") : dir.string();
  const int fd = ::open(d.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) throw AtomicWriteError(systemError("cannot open directory", d));
  if (::fsync(fd) != 0) {
    const std::string message = systemError("cannot fsync directory", d);
    ::close(fd);
    throw AtomicWriteError(message);
  }
  ::close(fd);
}

void writeFileAtomically(const std::string& path, const std::string& contents) {
  writeFileAtomically(path, contents, AtomicWriteHooks{});
}

void writeFileAtomically(const std::string& path, const std::string& contents,
                         const AtomicWriteHooks& hooks) {
  const std::string tmp = temporaryFor(path);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw AtomicWriteError(systemError("cannot create", tmp));
  TemporaryGuard guard(tmp);
  size_t done = 0;
  while (done < contents.size()) {
    const ssize_t w = ::write(fd, contents.data() + done, contents.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w < 0) {
      const std::string message = systemError("cannot write", tmp);
      ::close(fd);
      throw AtomicWriteError(message);
    }
    done += static_cast<size_t>(w);
  }
  if (::fsync(fd) != 0) {
    const std::string message = systemError("cannot fsync", tmp);
    ::close(fd);
    throw AtomicWriteError(message);
  }
  if (::close(fd) != 0) throw AtomicWriteError(systemError("cannot close", tmp));
  if (hooks.temp_written) hooks.temp_written();
  if (::rename(tmp.c_str(), path.c_str()) != 0)
    throw AtomicWriteError(systemError("cannot rename '" + tmp + "' onto", path));
  guard.release();
  fsyncDirectory(std::filesystem::path(path).parent_path());
  if (hooks.renamed) hooks.renamed();
}

bool isAtomicTemporary(std::string_view filename) {
  // "<target>.tmp.<pid>.<n>": the last two dot-separated parts are numbers.
  const size_t last = filename.rfind('.');
  if (last == std::string_view::npos || !allDigits(filename.substr(last + 1))) return false;
  const size_t pid = filename.rfind('.', last - 1);
  if (pid == std::string_view::npos || pid == 0 ||
      !allDigits(filename.substr(pid + 1, last - pid - 1)))
    return false;
  constexpr std::string_view kTag = ".tmp";
  return pid >= kTag.size() && filename.substr(pid - kTag.size(), kTag.size()) == kTag;
}

}  // namespace drcmpc
