// Runs a command line and captures its output (stdout and stderr together) and exit code.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace virep::testing {

struct CommandOutput {
  int code{-1};
  std::string out;
};

inline CommandOutput RunCommand(const std::string& command) {
  CommandOutput o;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return o;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), pipe)) > 0) o.out.append(buf, n);
  const int status = pclose(pipe);
  o.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return o;
}

}  // namespace virep::testing
