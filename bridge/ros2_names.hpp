// ROS 2's rules for a namespace (rmw_validate_namespace): '/'-separated tokens of letters, digits
// and '_', no token starting with a digit, no empty token ("a//b", a trailing '/'), and a length
// that keeps the longest topic compassd makes under it ("rt/<ns>/temperature") within ROS 2's 255.
// A leading '/' (absolute, as ROS 2 prints namespaces) is accepted and dropped: the topic names
// are built from the namespace without it. Header-only: the configuration parser uses it too.
#pragma once

#include <cctype>
#include <optional>
#include <string>

namespace compass::bridge::ros2 {

inline constexpr std::size_t kTopicNameMax = 255;
inline constexpr std::size_t kNamespaceMax = kTopicNameMax - sizeof("rt/") + 1 - sizeof("/temperature") + 1;

// The namespace without its leading '/', or nullopt with why in error.
inline std::optional<std::string> normalize_namespace(const std::string& ns, std::string& error) {
  std::string n = (!ns.empty() && ns.front() == '/') ? ns.substr(1) : ns;
  if (n.empty()) {
    error = "is empty (the root namespace): give the device a namespace of its own";
    return std::nullopt;
  }
  if (n.size() > kNamespaceMax) {
    error = "is longer than " + std::to_string(kNamespaceMax) + " characters";
    return std::nullopt;
  }
  bool token_start = true;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const auto c = static_cast<unsigned char>(n[i]);
    if (c == '/') {
      if (token_start) {
        error = "has an empty token at character " + std::to_string(i + 1) + " (\"//\" or a leading \"//\")";
        return std::nullopt;
      }
      token_start = true;
      continue;
    }
    if (!std::isalnum(c) && c != '_') {
      error = std::string("has '") + n[i] + "' at character " + std::to_string(i + 1) +
              " (only letters, digits, '_' and '/')";
      return std::nullopt;
    }
    if (token_start && std::isdigit(c)) {
      error = "has a token starting with a digit at character " + std::to_string(i + 1);
      return std::nullopt;
    }
    token_start = false;
  }
  if (token_start) {
    error = "ends with '/'";
    return std::nullopt;
  }
  return n;
}

}  // namespace compass::bridge::ros2
