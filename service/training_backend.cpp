#include "service/training_backend.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "io/episode_log.h"
#include "io/json_field_error.h"
#include "io/json_read.h"
#include "service/worker_protocol.h"
#include "trainer/train_config.h"

namespace drcmpc::service {
namespace {

using nlohmann::json;

// One training process, in a process group of its own so that cancelling kills its forked
// data-generation workers too.
class TrainingProcess {
 public:
  TrainingProcess(const std::string& exe, const std::string& store) {
    int sv[2];
    if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0)
      throw std::runtime_error(std::string("training: socketpair: ") + std::strerror(errno));
    std::vector<std::string> args = {
        exe,   "--training-worker-fd", std::to_string(sv[1]),     "--store",
        store, "--parent-pid",         std::to_string(::getpid())};
    std::vector<char*> cargs;
    for (auto& a : args) cargs.push_back(a.data());
    cargs.push_back(nullptr);
    pid_ = ::fork();
    if (pid_ < 0) throw std::runtime_error(std::string("training: fork: ") + std::strerror(errno));
    if (pid_ == 0) {
      ::setpgid(0, 0);
      ::fcntl(sv[1], F_SETFD, 0);
      ::dup2(2, 1);
      ::execv(cargs[0], cargs.data());
      ::_exit(127);
    }
    ::setpgid(pid_, pid_);  // also here: whichever runs first, the group exists before a kill
    ::close(sv[1]);
    fd_ = sv[0];
  }
  ~TrainingProcess() {
    if (fd_ >= 0) ::close(fd_);
    if (pid_ > 0) {
      if (!exited_) {
        ::kill(-pid_, SIGKILL);
        ::kill(pid_, SIGKILL);
      }
      int status = 0;
      ::waitpid(pid_, &status, 0);
    }
  }
  int fd() const { return fd_; }
  void finished() { exited_ = true; }
  std::string howItEnded() {
    int status = 0;
    if (::waitpid(pid_, &status, 0) != pid_) return "ended";
    pid_ = -1;
    return WIFSIGNALED(status) ? "was killed by signal " + std::to_string(WTERMSIG(status))
                               : "exited with status " + std::to_string(WEXITSTATUS(status));
  }

 private:
  pid_t pid_ = -1;
  int fd_ = -1;
  bool exited_ = false;
};

class ProcessTrainingBackend final : public TrainingBackend {
 public:
  ProcessTrainingBackend(std::string exe, std::string store, std::string base_dir,
                         std::string files_dir)
      : exe_(std::move(exe)),
        store_(std::move(store)),
        base_dir_(std::move(base_dir)),
        files_dir_(std::move(files_dir)) {}

  void checkConfig(const json& config) const override {
    confineScenarioFiles(config);
    try {
      trainConfigFromJson(config, base_dir_);
    } catch (const FieldError& e) {
      // Name the field inside the request body ("config.fit.samples").
      std::string message = e.what();
      if (message.rfind(e.field() + ": ", 0) == 0) message.erase(0, e.field().size() + 2);
      throw FieldError("config." + e.field(), withoutServerPaths(message));
    }
  }

  void checkRecords(const std::vector<json>& records) const override {
    if (trajectoriesFromRecords(records).empty())
      throw FieldError("records", "contain no episode (no header record)");
  }

  int trainAndPublish(const std::string& name, const json& config,
                      const JobProgress& progress) override {
    return run({{"kind", "train"}, {"name", name}, {"config", config}, {"base_dir", base_dir_}},
               progress);
  }

  int updateModelWithEpisodes(const std::string& name, const std::vector<json>& records,
                              const JobProgress& progress) override {
    return run({{"kind", "update"}, {"name", name}, {"records", records}}, progress);
  }

 private:
  int run(const json& job, const JobProgress& progress) {
    TrainingProcess child(exe_, store_);
    if (!writeFrame(child.fd(), job.dump()))
      throw std::runtime_error("the training process " + child.howItEnded() + " at start");
    double fraction = 0.0;
    std::string stage = "starting";
    for (;;) {
      pollfd p{child.fd(), POLLIN, 0};
      const int ready = ::poll(&p, 1, 100);
      if (ready == 0) {
        progress(fraction, stage);  // throws JobCancelled at shutdown: ~child kills the group
        continue;
      }
      std::string frame;
      if (ready < 0 || !readFrame(child.fd(), frame))
        throw std::runtime_error("the training process " + child.howItEnded() +
                                 " before it published");
      const json m = json::parse(frame, nullptr, false);
      if (m.is_discarded()) throw std::runtime_error("the training process sent a bad frame");
      if (m.contains("progress")) {
        fraction = m["progress"].get<double>();
        stage = m.value("stage", stage);
        progress(fraction, stage);
      } else if (m.contains("version")) {
        child.finished();
        return m["version"].get<int>();
      } else {
        child.finished();
        throw std::runtime_error(m.value("error", std::string("training failed")));
      }
    }
  }

  // A posted configuration names scenario files relative to training_base_dir; they must lie
  // inside training_files_dir once ".." and symbolic links are resolved, so that a client can
  // make the service read no other file (its errors could tell what is in one).
  void confineScenarioFiles(const json& config) const {
    namespace fs = std::filesystem;
    if (!config.contains("data") || !config["data"].is_object()) return;  // checked later
    const json& cases = config["data"].value("cases", json::array());
    if (!cases.is_array()) return;
    std::error_code ec;
    fs::path root = fs::weakly_canonical(files_dir_, ec);
    if (root.filename().empty()) root = root.parent_path();  // "dir/" ends in an empty element
    for (std::size_t k = 0; k < cases.size(); ++k) {
      if (!cases[k].is_string()) continue;
      const std::string field = "config.data.cases[" + std::to_string(k) + "]";
      const std::string text = cases[k].get<std::string>();
      // A path is cut at a NUL byte by every system call: "a.json\0x" would read a.json.
      if (text.find('\0') != std::string::npos)
        throw FieldError(field, "must not contain a NUL byte");
      const fs::path p = text;
      if (p.is_absolute())
        throw FieldError(field, "must be a path relative to the service's training_base_dir");
      const fs::path resolved = fs::weakly_canonical(fs::path(base_dir_) / p, ec);
      const auto [end, _] =
          std::mismatch(root.begin(), root.end(), resolved.begin(), resolved.end());
      if (ec || end != root.end())
        throw FieldError(field, "'" + p.string() +
                                    "' is outside the folder the service reads training files "
                                    "from (training_files_dir)");
      // Opened without blocking: a FIFO would hold this request's thread until a writer came.
      if (const std::string why = json_read::readRegularFile(resolved.string(), nullptr);
          !why.empty())
        throw FieldError(field + ".file", "'" + p.string() + "' " + why);
    }
  }

  // A message with the service's own folders taken out: a client learns the paths it sent,
  // relative to training_base_dir, never where the service lives.
  std::string withoutServerPaths(std::string message) const {
    namespace fs = std::filesystem;
    std::error_code ec;
    for (std::string dir : {base_dir_, fs::weakly_canonical(base_dir_, ec).string(), files_dir_,
                            fs::weakly_canonical(files_dir_, ec).string()}) {
      if (dir.empty() || dir == ".") continue;
      if (dir.back() != '/') dir += '/';
      for (std::size_t at; (at = message.find(dir)) != std::string::npos;)
        message.erase(at, dir.size());
    }
    return message;
  }

  std::string exe_, store_, base_dir_, files_dir_;
};

}  // namespace

std::unique_ptr<TrainingBackend> makeProcessTrainingBackend(std::string executable,
                                                            std::string store_root,
                                                            std::string base_dir,
                                                            std::string files_dir) {
  return std::make_unique<ProcessTrainingBackend>(std::move(executable), std::move(store_root),
                                                  std::move(base_dir), std::move(files_dir));
}

}  // namespace drcmpc::service
