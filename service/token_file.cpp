#include "service/token_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>

namespace drcmpc::service {

std::string loadOrCreateToken(const std::string& path) {
  if (std::ifstream in(path); in) {
    std::string token;
    std::getline(in, token);
    if (token.size() < 8)
      throw std::runtime_error("token file '" + path + "' holds no token of 8 or more characters");
    return token;
  }
  unsigned char bytes[16];
  std::ifstream random("/dev/urandom", std::ios::binary);
  if (!random.read(reinterpret_cast<char*>(bytes), sizeof bytes))
    throw std::runtime_error("cannot read /dev/urandom for a token");
  std::string token;
  static const char kHex[] = "0123456789abcdef";
  for (unsigned char b : bytes) {
    token += kHex[b >> 4];
    token += kHex[b & 15];
  }
  // O_EXCL: never overwrite a file another process created meanwhile; 0600: the owner's only.
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0)
    throw std::runtime_error("cannot create token file '" + path + "': " + std::strerror(errno));
  const std::string line = token + "\n";
  const bool ok = ::write(fd, line.data(), line.size()) == static_cast<ssize_t>(line.size());
  ::close(fd);
  if (!ok) throw std::runtime_error("cannot write token file '" + path + "'");
  return token;
}

}  // namespace drcmpc::service
