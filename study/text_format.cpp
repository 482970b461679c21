#include "study/text_format.h"

#include <cstdarg>
#include <cstdio>

namespace drcmpc {

std::string formatted(const char* printf_format, ...) {
  va_list args, measure;
  va_start(args, printf_format);
  va_copy(measure, args);
  const int n = std::vsnprintf(nullptr, 0, printf_format, measure);
  va_end(measure);
  std::string out;
  if (n > 0) {
    out.resize(static_cast<size_t>(n) + 1);  // vsnprintf writes the terminating NUL too
    std::vsnprintf(out.data(), out.size(), printf_format, args);
    out.resize(static_cast<size_t>(n));
  }
  va_end(args);
  return out;
}

}  // namespace drcmpc
