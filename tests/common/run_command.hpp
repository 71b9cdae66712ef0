// The one way a test runs a shell command and keeps what it printed: popen(3), all of stdout, and
// the exit code (-1 when the command could not be started or was killed by a signal). Redirect
// stderr in the command itself ("2>&1", "2>/dev/null") where the test wants it.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <functional>
#include <string>

namespace compass::test {

struct CommandResult {
  int exit_code = -1;
  int wait_status = -1;  // as pclose returned it
  std::string out;       // everything the command wrote to stdout
};

// `while_running` is called once the command has started, before its output is read (to act on
// the running program, e.g. publish what it waits for).
inline CommandResult run_command(const std::string& command, const std::function<void()>& while_running = {}) {
  CommandResult r;
  std::FILE* p = ::popen(command.c_str(), "r");
  if (p == nullptr) return r;
  if (while_running) while_running();
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) r.out.append(buf, n);
  r.wait_status = ::pclose(p);
  r.exit_code = r.wait_status != -1 && WIFEXITED(r.wait_status) ? WEXITSTATUS(r.wait_status) : -1;
  return r;
}

}  // namespace compass::test
