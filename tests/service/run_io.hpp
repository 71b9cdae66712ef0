// What the in-process service tests share: running the test's io_context in short slices until a
// condition holds and a scratch folder of their own.
#pragma once

#include <unistd.h>

#include <boost/asio/io_context.hpp>
#include <chrono>
#include <filesystem>
#include <functional>
#include <string>

namespace compass::test {

// Runs io 10 ms at a time until done() holds (true) or the timeout passes (false).
inline bool run_until(boost::asio::io_context& io, const std::function<bool()>& done, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() > end) return false;
    io.restart();
    io.run_for(std::chrono::milliseconds(10));
  }
  return true;
}

inline void run_for(boost::asio::io_context& io, std::chrono::milliseconds d) {
  run_until(io, [] { return false; }, d);
}

// <temp>/<name>-<pid>-<n>, created: a new one on every call, the pid keeps concurrent runs apart.
inline std::string temp_dir(const std::string& name) {
  static int n = 0;
  const auto dir =
      std::filesystem::temp_directory_path() / (name + "-" + std::to_string(getpid()) + "-" + std::to_string(n++));
  std::filesystem::create_directories(dir);
  return dir.string();
}

}  // namespace compass::test
