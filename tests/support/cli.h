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

inline CliResult runCli(const std::string& args) {
  const std::string cmd = std::string(QUIETSTEP_CLI) + " " + args + " 2>&1";
  CliResult r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buffer{};
  while (fgets(buffer.data(), buffer.size(), pipe) != nullptr) r.out += buffer.data();
  const int raw = pclose(pipe);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return r;
}

}  // namespace quietstep::test
