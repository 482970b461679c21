#pragma once
// The command-line parsing of every drcmpc program (drcmpc, drcmpc-client): "--name value"
// options, "--name" flags and positionals. Errors go through usage(), which names the option and
// exits 2; the program name in the message comes from parse().
#include <map>
#include <string>
#include <vector>

namespace drcmpc {

struct CommandLine {
  std::string program;  // for messages: "drcmpc", "drcmpc-client"
  std::vector<std::string> positional;
  std::map<std::string, std::string> options;
  std::vector<std::string> flags;  // options without a value
  bool has(const std::string& name) const { return options.count(name) > 0; }
  bool flag(const std::string& name) const;
  std::string get(const std::string& name, const std::string& fallback = "") const;
};

// Prints "program: why" and the help hint to stderr, exits 2.
[[noreturn]] void usageError(const std::string& program, const std::string& why);

// argv[from..]: options in `valued` take a value, those in `flags` do not; anything else
// starting with "--" is a usage error.
CommandLine parseCommandLine(const std::string& program, int argc, char** argv, int from,
                             const std::vector<std::string>& valued,
                             const std::vector<std::string>& flags = {});

// text as a whole number in [0, max], or a usage error naming `what` (std::stoi would accept
// "8x" and throw on 20 digits).
unsigned long long wholeNumber(const CommandLine& a, const std::string& what,
                               const std::string& text, unsigned long long max);
// Option `name` as a whole number in [0, max]; fallback when it is absent.
unsigned long long countOption(const CommandLine& a, const std::string& name,
                               unsigned long long fallback, unsigned long long max);
// Option `name` as a finite number; fallback when it is absent.
double numberOption(const CommandLine& a, const std::string& name, double fallback);

}  // namespace drcmpc
