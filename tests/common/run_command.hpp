// The one way a test runs a shell command and keeps what it printed: popen(3), stdout, and the
// exit code (-1 when the command could not be started or was killed by a signal). Redirect
// stderr in the command itself ("2>&1", "2>/dev/null") where the test wants it.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <functional>
#include <optional>
#include <string>

namespace compass::test {

struct CommandResult {
  int exit_code = -1;
  int wait_status = -1;  // as pclose returned it
  std::string out;       // everything the command wrote to stdout
};

// A command left running while the test reads its stdout as it comes (a program that announces
// what it opened, then keeps serving). The destructor waits for it to end, as pclose does.
class RunningCommand {
 public:
  explicit RunningCommand(const std::string& command) : pipe_(::popen(command.c_str(), "r")) {}
  ~RunningCommand() { (void)wait(); }
  RunningCommand(const RunningCommand&) = delete;
  RunningCommand& operator=(const RunningCommand&) = delete;

  bool started() const { return pipe_ != nullptr; }

  // The next line without its newline; nothing once the output has ended.
  std::optional<std::string> read_line() {
    if (pipe_ == nullptr) return std::nullopt;
    std::string line;
    char buf[512];
    while (std::fgets(buf, sizeof buf, pipe_) != nullptr) {
      line += buf;
      if (line.back() == '\n') {
        line.pop_back();
        return line;
      }
    }
    if (line.empty()) return std::nullopt;
    return line;
  }

  // Everything still to come, up to the end of the output.
  std::string read_rest() {
    std::string out;
    if (pipe_ == nullptr) return out;
    char buf[4096];
    for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, pipe_)) > 0;) out.append(buf, n);
    return out;
  }

  // Waits for the command to end; its wait status as pclose returned it (-1: not started or
  // already waited for).
  int wait() {
    if (pipe_ == nullptr) return -1;
    const int status = ::pclose(pipe_);
    pipe_ = nullptr;
    return status;
  }

 private:
  std::FILE* pipe_;
};

// `while_running` is called once the command has started, before its output is read (to act on
// the running program, e.g. publish what it waits for).
inline CommandResult run_command(const std::string& command, const std::function<void()>& while_running = {}) {
  CommandResult r;
  RunningCommand c(command);
  if (!c.started()) return r;
  if (while_running) while_running();
  r.out = c.read_rest();
  r.wait_status = c.wait();
  r.exit_code = r.wait_status != -1 && WIFEXITED(r.wait_status) ? WEXITSTATUS(r.wait_status) : -1;
  return r;
}

}  // namespace compass::test
