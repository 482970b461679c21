#include "io/fd_io.h"

#include <unistd.h>

#include <cerrno>
#include <limits>

namespace drcmpc {

bool writeAll(int fd, const void* data, std::size_t n) {
  const char* p = static_cast<const char*>(data);
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

bool readAll(int fd, void* data, std::size_t n) {
  char* p = static_cast<char*>(data);
  while (n > 0) {
    const ssize_t r = ::read(fd, p, n);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return false;
    p += r;
    n -= static_cast<std::size_t>(r);
  }
  return true;
}

bool writeFrame(int fd, std::string_view bytes) {
  if (bytes.size() > std::numeric_limits<std::uint32_t>::max()) return false;
  const auto n = static_cast<std::uint32_t>(bytes.size());
  std::string frame;
  frame.reserve(4 + bytes.size());
  frame += static_cast<char>(n & 0xff);
  frame += static_cast<char>((n >> 8) & 0xff);
  frame += static_cast<char>((n >> 16) & 0xff);
  frame += static_cast<char>(n >> 24);
  frame += bytes;
  return writeAll(fd, frame.data(), frame.size());
}

bool readFrame(int fd, std::string& bytes, std::uint32_t max_bytes) {
  unsigned char head[4];
  if (!readAll(fd, head, 4)) return false;
  const std::uint32_t n =
      head[0] | (head[1] << 8) | (head[2] << 16) | (static_cast<std::uint32_t>(head[3]) << 24);
  if (n > max_bytes) return false;
  bytes.resize(n);
  return readAll(fd, bytes.data(), n);
}

}  // namespace drcmpc
