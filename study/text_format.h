#pragma once
// printf-style formatting into a std::string as long as the text needs: no fixed buffer, so a
// long label or evidence line is never cut off.
#include <string>

namespace drcmpc {

std::string formatted(const char* printf_format, ...) __attribute__((format(printf, 1, 2)));

}  // namespace drcmpc
