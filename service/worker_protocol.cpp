#include "service/worker_protocol.h"

#include <unistd.h>

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <cerrno>
#include <cstdint>
#include <stdexcept>

namespace drcmpc::service {
namespace {

// A frame larger than this is a protocol error, not a plan (a 16-obstacle response is ~20 KB).
constexpr std::uint32_t kMaxFrame = 64u << 20;

bool writeAll(int fd, const char* p, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

bool readAll(int fd, char* p, std::size_t n) {
  while (n > 0) {
    const ssize_t r = ::read(fd, p, n);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return false;
    p += r;
    n -= static_cast<std::size_t>(r);
  }
  return true;
}

template <class T>
std::string encodeAny(const T& m) {
  eprosima::fastcdr::FastBuffer buffer;
  eprosima::fastcdr::Cdr cdr(buffer);
  m.serialize(cdr);
  return std::string(buffer.getBuffer(), cdr.getSerializedDataLength());
}

template <class T>
T decodeAny(const std::string& bytes) {
  std::string copy = bytes;  // FastBuffer wants a mutable buffer
  eprosima::fastcdr::FastBuffer buffer(copy.data(), copy.size());
  eprosima::fastcdr::Cdr cdr(buffer);
  T m;
  try {
    m.deserialize(cdr);
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("worker protocol: malformed frame: ") + e.what());
  }
  return m;
}

}  // namespace

bool writeFrame(int fd, const std::string& bytes) {
  const auto n = static_cast<std::uint32_t>(bytes.size());
  // One write for head and body: a reader woken by a lone head would block again on the body,
  // and on a busy machine the writer may not run again for milliseconds (the woken reader
  // preempts it).
  std::string frame;
  frame.reserve(4 + bytes.size());
  frame += static_cast<char>(n & 0xff);
  frame += static_cast<char>((n >> 8) & 0xff);
  frame += static_cast<char>((n >> 16) & 0xff);
  frame += static_cast<char>(n >> 24);
  frame += bytes;
  return writeAll(fd, frame.data(), frame.size());
}

bool readFrame(int fd, std::string& bytes) {
  unsigned char head[4];
  if (!readAll(fd, reinterpret_cast<char*>(head), 4)) return false;
  const std::uint32_t n =
      head[0] | (head[1] << 8) | (head[2] << 16) | (static_cast<std::uint32_t>(head[3]) << 24);
  if (n > kMaxFrame) return false;
  bytes.resize(n);
  return readAll(fd, bytes.data(), n);
}

std::string encode(const msg::PlanRequestMsg& m) { return encodeAny(m); }
std::string encode(const msg::PlanResponseMsg& m) { return encodeAny(m); }
msg::PlanRequestMsg decodeRequest(const std::string& b) {
  return decodeAny<msg::PlanRequestMsg>(b);
}
msg::PlanResponseMsg decodeResponse(const std::string& b) {
  return decodeAny<msg::PlanResponseMsg>(b);
}

}  // namespace drcmpc::service
