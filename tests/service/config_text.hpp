// What the configuration tests share: a configuration text parsed as the file "test.toml" on the
// host "hostA", and looking for an error among those it reported.
#pragma once

#include <string>

#include "service/config.hpp"

namespace compass::test {

inline service::ConfigResult parse(const std::string& text) {
  return service::parse_config_text(text, "test.toml", "hostA");
}

// Whether one of the reported errors contains needle.
inline bool has_error(const service::ConfigResult& r, const std::string& needle) {
  for (const auto& e : r.errors) {
    if (e.find(needle) != std::string::npos) return true;
  }
  return false;
}

// Every reported error, a line each (for a failing assertion's message).
inline std::string all_errors(const service::ConfigResult& r) {
  std::string s;
  for (const auto& e : r.errors) s += e + "\n";
  return s;
}

}  // namespace compass::test
