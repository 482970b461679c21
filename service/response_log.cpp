#include "service/response_log.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "service/iso_time.h"

namespace drcmpc::service {
namespace fs = std::filesystem;
namespace {

constexpr std::uint64_t kIndexStride = 64;
constexpr std::string_view kPrefix = R"({"record":"plan","seq":)";

// Log files in dir, ascending by index.
std::vector<std::pair<int, fs::path>> logFiles(const std::string& dir) {
  std::vector<std::pair<int, fs::path>> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (int k = logFileIndex(e.path().filename().string()); k > 0) out.emplace_back(k, e.path());
  std::sort(out.begin(), out.end());
  return out;
}

// Reads [offset, offset + max_bytes) of a file (to its end when max_bytes is npos).
std::string readRange(const fs::path& p, std::size_t offset, std::size_t max_bytes) {
  std::ifstream in(p, std::ios::binary);
  if (!in) return {};
  in.seekg(0, std::ios::end);
  const std::size_t size = static_cast<std::size_t>(in.tellg());
  if (offset >= size) return {};
  const std::size_t n = std::min(size - offset, max_bytes);
  std::string s(n, '\0');
  in.seekg(static_cast<std::streamoff>(offset));
  in.read(s.data(), static_cast<std::streamsize>(n));
  s.resize(static_cast<std::size_t>(in.gcount()));
  return s;
}

// seq of a line written by appendPlan without parsing it all; nullopt for any other line.
std::optional<std::uint64_t> fastSeq(std::string_view line) {
  if (line.substr(0, kPrefix.size()) != kPrefix) return std::nullopt;
  std::uint64_t v = 0;
  std::size_t k = kPrefix.size(), digits = 0;
  for (; k < line.size() && line[k] >= '0' && line[k] <= '9' && digits < 19; ++k, ++digits)
    v = v * 10 + static_cast<std::uint64_t>(line[k] - '0');
  if (digits == 0 || k >= line.size() || line[k] != ',') return std::nullopt;
  return v;
}

// seq of a complete line: the fast path, else a full parse; nullopt when the line is bad.
std::optional<std::uint64_t> lineSeq(std::string_view line, nlohmann::json* parsed) {
  if (!parsed)
    if (auto s = fastSeq(line)) return s;
  try {
    nlohmann::json j = nlohmann::json::parse(line.begin(), line.end());
    if (!j.is_object() || !j.contains("seq") || !j["seq"].is_number_unsigned()) return std::nullopt;
    const auto s = j["seq"].get<std::uint64_t>();
    if (parsed) *parsed = std::move(j);
    return s;
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;
  }
}

}  // namespace

std::string logFileName(int index) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "drcmpc-log.%06d.jsonl", index);
  return buf;
}

int logFileIndex(const std::string& name) {
  int k = 0;
  char tail[8] = {0};
  if (name.size() != 23 || std::sscanf(name.c_str(), "drcmpc-log.%6d.%5s", &k, tail) != 2 ||
      std::string(tail) != "jsonl")
    return 0;
  return k;
}

ResponseLog::ResponseLog(std::string dir, std::size_t rotate_bytes)
    : dir_(std::move(dir)), rotate_bytes_(rotate_bytes) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw std::runtime_error("log: cannot create '" + dir_ + "': " + ec.message());
  const auto files = logFiles(dir_);
  if (!files.empty()) file_index_ = files.back().first;
  // Recover seq from the newest file that has a complete, well-formed line.
  for (auto f = files.rbegin(); f != files.rend() && seq_ == 0; ++f) {
    const std::string text = readRange(f->second, 0, std::string::npos);
    std::size_t end = text.rfind('\n');
    while (end != std::string::npos && seq_ == 0) {
      const std::size_t begin = end == 0 ? std::string::npos : text.rfind('\n', end - 1);
      const std::size_t from = begin == std::string::npos ? 0 : begin + 1;
      if (auto s = lineSeq(std::string_view(text).substr(from, end - from), nullptr)) seq_ = *s;
      if (from == 0) break;
      end = from - 1;
    }
  }
  openNext();
}

ResponseLog::~ResponseLog() {
  if (fd_ >= 0) {
    ::fsync(fd_);
    ::close(fd_);
  }
}

void ResponseLog::openNext() {
  if (fd_ >= 0) {
    ::fsync(fd_);
    ::close(fd_);
  }
  ++file_index_;
  const std::string path = (fs::path(dir_) / logFileName(file_index_)).string();
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error("log: cannot open '" + path + "': " + std::strerror(errno));
  file_bytes_ = 0;
  index_.clear();
}

std::uint64_t ResponseLog::appendPlan(const std::string& source, const std::string& client_id,
                                      const nlohmann::json& model, const std::string& request_json,
                                      const std::string& response_json) {
  // Everything but seq and time is formatted outside the lock.
  std::string tail;
  tail.reserve(256 + request_json.size() + response_json.size());
  tail += R"(","source":)";
  tail += nlohmann::json(source).dump();
  tail += R"(,"client_id":)";
  tail += nlohmann::json(client_id).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  tail += R"(,"model":)";
  tail += model.dump();
  tail += R"(,"request":)";
  tail += request_json;
  tail += R"(,"response":)";
  tail += response_json;
  tail += "}\n";

  std::lock_guard<std::mutex> lock(mutex_);
  const std::uint64_t seq = seq_ + 1;
  std::string line;
  line.reserve(tail.size() + 64);
  line += kPrefix;
  line += std::to_string(seq);
  line += R"(,"time":")";
  line += isoTimeNow();
  line += tail;
  if (file_bytes_ > 0 && file_bytes_ + line.size() > rotate_bytes_) openNext();
  if ((seq - 1) % kIndexStride == 0) index_.emplace_back(seq, file_bytes_);
  std::size_t done = 0;
  while (done < line.size()) {
    const ssize_t w = ::write(fd_, line.data() + done, line.size() - done);
    if (w < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(std::string("log: write failed: ") + std::strerror(errno));
    }
    done += static_cast<std::size_t>(w);
  }
  file_bytes_ += line.size();
  seq_ = seq;
  return seq;
}

void ResponseLog::flush() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (fd_ >= 0) ::fsync(fd_);
}

std::uint64_t ResponseLog::lastSeq() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return seq_;
}

std::string ResponseLog::currentFile() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return (fs::path(dir_) / logFileName(file_index_)).string();
}

LogPage ResponseLog::read(std::uint64_t after, std::size_t limit) const {
  LogPage page;
  int current = 0;
  std::size_t committed = 0, seek = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    page.last_seq = seq_;
    current = file_index_;
    committed = file_bytes_;
    // The newest indexed line at or before the first wanted seq, in the current file.
    for (const auto& [s, offset] : index_)
      if (s <= after + 1) seek = offset;
  }
  if (after >= page.last_seq || limit == 0) return page;
  const auto files = logFiles(dir_);
  for (std::size_t f = 0; f < files.size() && page.records.size() < limit; ++f) {
    const auto& [index, path] = files[f];
    if (index > current) break;
    // Skip a whole file when the next one starts at or before the first wanted seq.
    if (f + 1 < files.size() && files[f + 1].first <= current) {
      const std::string head = readRange(files[f + 1].second, 0, 64);
      if (auto s = fastSeq(head); s && *s <= after + 1) continue;
    }
    const bool is_current = index == current;
    const std::size_t from = is_current ? seek : 0;
    const std::string text =
        readRange(path, from, is_current ? committed - from : std::string::npos);
    const std::string name = path.filename().string();
    std::size_t pos = 0;
    while (pos < text.size() && page.records.size() < limit) {
      const std::size_t nl = text.find('\n', pos);
      if (nl == std::string::npos) {
        page.problems.push_back({name, from + pos, "torn"});
        break;
      }
      const std::size_t line_start = from + pos;
      const std::string_view line(text.data() + pos, nl - pos);
      pos = nl + 1;
      if (auto s = fastSeq(line); s && *s <= after) continue;
      nlohmann::json j;
      const auto s = lineSeq(line, &j);
      if (!s) {
        page.problems.push_back({name, line_start, "unparsable"});
        continue;
      }
      if (*s > after) page.records.push_back(std::move(j));
    }
  }
  return page;
}

}  // namespace drcmpc::service
