#pragma once
// Runs the quietstep command as a user would (QUIETSTEP_CLI: the built binary) and captures what
// it prints.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace quietstep::test {

struct CliResult {
  int status = -1;  // the exit status (-1: did not exit normally)
  std::string out;  // stdout and stderr
};

// A shell command line (its stderr joined to stdout).
inline CliResult runShell(const std::string& command) {
  const std::string cmd = command + " 2>&1";
  CliResult r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buffer{};
  while (fgets(buffer.data(), buffer.size(), pipe) != nullptr) r.out += buffer.data();
  const int raw = pclose(pipe);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return r;
}

inline CliResult runCli(const std::string& args) { return runShell(std::string(QUIETSTEP_CLI) + " " + args); }

}  // namespace quietstep::test
