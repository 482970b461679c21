#pragma once
// Small checked readers for the JSON files of io/ (scenarios, episode logs, training and study
// configurations): each names the field it fails on. `field` is the full dotted path.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "io/json_field_error.h"

namespace drcmpc::json_read {

using nlohmann::json;

inline std::string join(const std::string& prefix, const std::string& key) {
  return prefix.empty() ? key : prefix + "." + key;
}

inline const json& requireObject(const json& j, const std::string& field) {
  if (!j.is_object()) throw FieldError(field.empty() ? "(top level)" : field, "must be an object");
  return j;
}

inline void rejectUnknown(const json& j, std::initializer_list<const char*> known,
                          const std::string& prefix) {
  requireObject(j, prefix);
  const std::set<std::string> names(known.begin(), known.end());
  for (auto it = j.begin(); it != j.end(); ++it)
    if (!names.count(it.key())) {
      std::string list;
      for (const char* k : known) list += std::string(list.empty() ? "" : ", ") + k;
      throw FieldError(join(prefix, it.key()), "is not a known field (known: " + list + ")");
    }
}

inline double toNumber(const json& v, const std::string& field) {
  if (!v.is_number()) throw FieldError(field, "must be a number");
  const double x = v.get<double>();
  if (!std::isfinite(x)) throw FieldError(field, "must be a finite number");
  return x;
}

inline double number(const json& j, const char* key, const std::string& prefix) {
  auto it = j.find(key);
  if (it == j.end()) throw FieldError(join(prefix, key), "is missing");
  return toNumber(*it, join(prefix, key));
}

inline void optionalNumber(const json& j, const char* key, const std::string& prefix, double& v) {
  if (auto it = j.find(key); it != j.end()) v = toNumber(*it, join(prefix, key));
}

inline long long integer(const json& v, const std::string& field, long long lo, long long hi) {
  if (!v.is_number_integer()) throw FieldError(field, "must be an integer");
  const long long x = v.get<long long>();
  if (x < lo || x > hi)
    throw FieldError(field, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return x;
}

inline void optionalInt(const json& j, const char* key, const std::string& prefix, int& v, int lo,
                        int hi) {
  if (auto it = j.find(key); it != j.end())
    v = static_cast<int>(integer(*it, join(prefix, key), lo, hi));
}

inline std::string string(const json& v, const std::string& field) {
  if (!v.is_string()) throw FieldError(field, "must be a string");
  return v.get<std::string>();
}

inline void optionalString(const json& j, const char* key, const std::string& prefix,
                           std::string& v) {
  if (auto it = j.find(key); it != j.end()) v = string(*it, join(prefix, key));
}

inline void optionalBool(const json& j, const char* key, const std::string& prefix, bool& v) {
  if (auto it = j.find(key); it != j.end()) {
    if (!it->is_boolean()) throw FieldError(join(prefix, key), "must be true or false");
    v = it->get<bool>();
  }
}

// Parses JSON text like json::parse, but refuses a key given twice in one object with a
// FieldError naming its path ("obstacles[0].px"): nlohmann::json keeps the last value silently,
// so a log reader or proxy that keeps the first would see another request than the one served.
// Syntax errors are json::parse_error, as from json::parse. Every JSON the service and the
// command-line tools read goes through here.
// The parse_error id of a number too large for a double (nlohmann::json's out_of_range id).
constexpr int kNumberOverflow = 406;

// Bounds on what one parse may build, checked as it goes: a 1 MB text of "[]," is 349,000
// arrays (tens of megabytes) before any field could be checked.
struct SizeLimits {
  std::size_t max_values = static_cast<std::size_t>(-1);      // every value, containers included
  std::size_t max_containers = static_cast<std::size_t>(-1);  // arrays and objects
};

// Thrown by parseStrict past a SizeLimits bound; what() says which.
class SizeExceeded : public std::runtime_error {
 public:
  SizeExceeded(const std::string& what, bool containers_)
      : std::runtime_error(what), containers(containers_) {}
  bool containers;  // the bound on arrays and objects (else on values)
};

inline json parseStrict(std::string_view text, const SizeLimits& limits = {}) {
  struct Level {
    bool is_object = false;
    std::set<std::string> keys;
    std::string key;        // the key being read (objects)
    std::size_t index = 0;  // the element being read (arrays)
  };
  std::vector<Level> levels;
  auto path = [&levels](const std::string& last) {
    // Appends, not "[" + std::to_string(k) + "]": GCC 12 warns (-Wrestrict, a false positive).
    std::string p;
    for (std::size_t k = 0; k + 1 < levels.size(); ++k) {
      if (levels[k].is_object) {
        if (!p.empty()) p += '.';
        p += levels[k].key;
      } else {
        p += '[';
        p += std::to_string(levels[k].index);
        p += ']';
      }
    }
    if (!p.empty()) p += '.';
    p += last;
    return p;
  };
  auto element_done = [&levels] {
    if (!levels.empty() && !levels.back().is_object) ++levels.back().index;
  };
  std::size_t values = 0, containers = 0;
  auto count = [&](bool container) {
    if (++values > limits.max_values)
      throw SizeExceeded("more than " + std::to_string(limits.max_values) + " JSON values", false);
    if (container && ++containers > limits.max_containers)
      throw SizeExceeded(
          "more than " + std::to_string(limits.max_containers) + " JSON arrays and objects", true);
  };
  const json::parser_callback_t check = [&](int, json::parse_event_t event, json& value) {
    switch (event) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start:
        count(true);
        levels.push_back(Level{event == json::parse_event_t::object_start, {}, {}, 0});
        break;
      case json::parse_event_t::key: {
        const std::string key = value.get<std::string>();
        if (!levels.back().keys.insert(key).second)
          throw FieldError(path(key), "is given twice (a key may appear once in an object)");
        levels.back().key = key;
        break;
      }
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        levels.pop_back();
        element_done();
        break;
      case json::parse_event_t::value:
        count(false);
        element_done();
        break;
    }
    return true;
  };
  try {
    return json::parse(text.begin(), text.end(), check);
  } catch (const json::out_of_range& e) {
    // A number beyond a double (1e999): nlohmann::json reports it as out_of_range, which
    // readers that expect syntax errors as parse_error would not catch. It is a syntax error.
    throw json::parse_error::create(kNumberOverflow, 0, e.what(), nullptr);
  }
}

// A syntax error's description without the text the parser last read ("last read: 'root:x:0'"):
// a file named in a request may not be the client's to see.
inline std::string syntaxError(const json::parse_error& e) {
  std::string what = e.what();
  if (const auto cut = what.find("; last read:"); cut != std::string::npos) what.erase(cut);
  return what;
}

// Why path cannot be read as a regular file ("" when it can), without ever blocking: a FIFO
// (or a device) named as a file would block an open() until a writer appears, so it is opened
// with O_NONBLOCK and then refused by fstat unless it is a regular file. On success the text is
// in *text.
inline std::string readRegularFile(const std::string& path, std::string* text) {
  if (path.find('\0') != std::string::npos) return "contains a NUL byte";
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) return std::string("cannot be opened (") + std::strerror(errno) + ")";
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return "is not a regular file";
  }
  if (!text) {
    ::close(fd);
    return "";
  }
  std::string out;
  char chunk[65536];
  for (;;) {
    const ssize_t n = ::read(fd, chunk, sizeof chunk);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      ::close(fd);
      return std::string("cannot be read (") + std::strerror(errno) + ")";
    }
    if (n == 0) break;
    out.append(chunk, static_cast<std::size_t>(n));
  }
  ::close(fd);
  *text = std::move(out);
  return "";
}

// Parses a whole file; errors name the file (and line/column for syntax errors).
inline json parseFile(const std::string& path) {
  std::string text;
  if (const std::string why = readRegularFile(path, &text); !why.empty())
    throw FieldError("file", "'" + path + "' " + why);
  try {
    return parseStrict(text);
  } catch (const json::parse_error& e) {
    throw FieldError("file", "'" + path + "' is not valid JSON: " + syntaxError(e));
  }
}

}  // namespace drcmpc::json_read
