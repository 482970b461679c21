#pragma once
// The response log: every plan the service computed (status solved, solved_soft or fallback;
// refused requests change nothing), one JSON line each, in the simulator's record schema
// (docs/service.md):
//   {"record":"plan","seq":N,"time":"...Z","source":"http"|"dds","client_id":"...",
//    "model":{"name","version"}|null,"request":{...},"response":{...}}
// where "request" and "response" are exactly toJson(PlanRequest) and toJson(PlanResponse), the
// objects of the simulator's step records.
//
// Files DIR/drcmpc-log.000001.jsonl, .000002, ...: a new file once the current one reaches
// rotate_bytes, and a new file at every start (so a torn line can only ever be the last line of
// a file). seq continues across restarts: at start the last complete line of the newest file
// that has one gives it. Each line is written with one write(2) under a mutex, so lines never
// interleave and a kill loses nothing already answered; only a crash of the machine can leave a
// torn last line, which readers skip and report.
#include <cstdint>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace drcmpc::service {

struct LogLineProblem {
  std::string file;
  std::uint64_t offset = 0;  // byte offset of the line's start in that file
  std::string reason;        // "torn" (no newline at the end of a file) or "unparsable"
};

struct LogPage {
  std::vector<nlohmann::json> records;  // seq > after, ascending, at most limit
  std::vector<LogLineProblem> problems;
  std::uint64_t last_seq = 0;  // of the newest record written so far
};

class ResponseLog {
 public:
  ResponseLog(std::string dir, std::size_t rotate_bytes);
  ~ResponseLog();
  ResponseLog(const ResponseLog&) = delete;
  ResponseLog& operator=(const ResponseLog&) = delete;

  // Appends one plan record and returns its seq. request_json and response_json are compact
  // JSON text of one object each (the caller has them already: the response's is also the HTTP
  // answer, so it is serialised once).
  std::uint64_t appendPlan(const std::string& source, const std::string& client_id,
                           const nlohmann::json& model, const std::string& request_json,
                           const std::string& response_json);
  // Records with seq > after, at most limit, with every bad line met on the way.
  LogPage read(std::uint64_t after, std::size_t limit) const;
  // fsync the current file (shutdown).
  void flush();

  std::uint64_t lastSeq() const;
  const std::string& dir() const { return dir_; }
  std::string currentFile() const;

 private:
  void openNext();  // mutex_ held (or constructor)

  std::string dir_;
  std::size_t rotate_bytes_;
  mutable std::mutex mutex_;
  int fd_ = -1;
  int file_index_ = 0;
  std::size_t file_bytes_ = 0;
  std::uint64_t seq_ = 0;
  // (seq, byte offset) of every kIndexStride-th line of the current file, so that a reader
  // polling for the newest records seeks instead of scanning the whole file.
  std::vector<std::pair<std::uint64_t, std::size_t>> index_;
};

// Helpers shared with readers outside the service (tests, tools).
std::string logFileName(int index);  // drcmpc-log.000001.jsonl
// Index of a log file name, or 0 if it is not one.
int logFileIndex(const std::string& file_name);

}  // namespace drcmpc::service
