#include "io/command_line.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace drcmpc {

bool CommandLine::flag(const std::string& name) const {
  return std::find(flags.begin(), flags.end(), name) != flags.end();
}

std::string CommandLine::get(const std::string& name, const std::string& fallback) const {
  auto it = options.find(name);
  return it == options.end() ? fallback : it->second;
}

void usageError(const std::string& program, const std::string& why) {
  std::fprintf(stderr, "%s: %s\n(see %s --help)\n", program.c_str(), why.c_str(), program.c_str());
  std::exit(2);
}

CommandLine parseCommandLine(const std::string& program, int argc, char** argv, int from,
                             const std::vector<std::string>& valued,
                             const std::vector<std::string>& flags) {
  CommandLine a;
  a.program = program;
  for (int k = from; k < argc; ++k) {
    const std::string s = argv[k];
    if (s.rfind("--", 0) == 0) {
      if (std::find(flags.begin(), flags.end(), s) != flags.end()) {
        if (!a.flag(s)) a.flags.push_back(s);
        continue;
      }
      if (std::find(valued.begin(), valued.end(), s) == valued.end())
        usageError(program, "unknown option " + s);
      if (k + 1 >= argc) usageError(program, s + " needs a value");
      a.options[s] = argv[++k];
    } else {
      a.positional.push_back(s);
    }
  }
  return a;
}

unsigned long long wholeNumber(const CommandLine& a, const std::string& what,
                               const std::string& text, unsigned long long max) {
  if (text.empty() || text.size() > 18 ||
      text.find_first_not_of("0123456789") != std::string::npos || std::stoull(text) > max)
    usageError(a.program,
               what + " must be a whole number <= " + std::to_string(max) + ", got '" + text + "'");
  return std::stoull(text);
}

unsigned long long countOption(const CommandLine& a, const std::string& name,
                               unsigned long long fallback, unsigned long long max) {
  return a.has(name) ? wholeNumber(a, name, a.get(name), max) : fallback;
}

double numberOption(const CommandLine& a, const std::string& name, double fallback) {
  if (!a.has(name)) return fallback;
  const std::string s = a.get(name);
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0' || !std::isfinite(v))
    usageError(a.program, name + " must be a finite number, got '" + s + "'");
  return v;
}

}  // namespace drcmpc
