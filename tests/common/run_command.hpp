// tests/common/run_command.hpp — run a shell command from a test and keep what it printed.
//
//   const testing_util::CommandRun r = testing_util::run_command(std::string(MOTHER_BIN) + " info
//   x"); EXPECT_EQ(r.exit_code, 2) << r.out;
//
// Header-only so every room's test executable can use it without a link dependency. Pitfalls:
// with merge_stderr the command gets " 2>&1" appended (do not redirect stderr yourself then);
// exit_code is -1 when the command was killed by a signal or could not start.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace mother::testing_util {

struct CommandRun {
  std::string out;     // stdout (and stderr with merge_stderr)
  int exit_code = -1;  // the command's exit status, -1 if it did not exit normally
};

inline CommandRun run_command(const std::string& cmd, bool merge_stderr = true) {
  CommandRun r;
  FILE* p = popen((merge_stderr ? cmd + " 2>&1" : cmd).c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int st = pclose(p);
  r.exit_code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

}  // namespace mother::testing_util
