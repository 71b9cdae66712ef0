// What every integration test shares: where the executables are, the loopback DDS profile (the
// network rule: no participant outside a namespace may use the real interface), polling with a
// deadline, a text's lines, and a fresh scratch directory named after the test and this process.
#pragma once

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace compass::test {

inline const std::string kBin = COMPASS_BIN_DIR;
inline const std::string kLoopback = "file://" COMPASS_SOURCE_DIR "/deploy/cyclonedds/loopback.xml";

// Polls pred every 10 ms until it holds (true) or the timeout passes (false).
inline bool wait_until(const std::function<bool()>& pred, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

// The text split at its newlines (a last line without one counts too).
inline std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// <temp>/<name>-<pid>, emptied and created: the pid keeps concurrent runs (other work trees, ctest
// -j) apart.
inline std::string scratch_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / (name + "-" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

}  // namespace compass::test
