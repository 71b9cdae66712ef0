#include "service/device_defaults.hpp"

#include <algorithm>

namespace compass::service {

namespace {
void expand_name(toml::node& node, const std::string& name) {
  if (auto* s = node.as_string()) {
    std::string v = s->get();
    for (std::size_t at = 0; (at = v.find("{name}", at)) != std::string::npos; at += name.size()) v.replace(at, 6, name);
    *s = std::move(v);  // assigning the value keeps the node's source position
  } else if (auto* t = node.as_table()) {
    for (auto&& [key, child] : *t) expand_name(child, name);
  } else if (auto* a = node.as_array()) {
    for (auto& child : *a) expand_name(child, name);
  }
}

void take_missing(toml::table& into, toml::table& defaults, const std::string& name, bool top_level) {
  for (auto&& [key, node] : defaults) {
    if (top_level && std::find(std::begin(kPerDeviceOnlyKeys), std::end(kPerDeviceOnlyKeys), key.str()) !=
                         std::end(kPerDeviceOnlyKeys)) {
      continue;
    }
    toml::node* mine = into.get(key);
    if (mine == nullptr) {
      node.visit([&](auto& n) { into.insert(key, std::move(n)); });
      expand_name(*into.get(key), name);
    } else if (mine->is_table() && node.is_table()) {
      take_missing(*mine->as_table(), *node.as_table(), name, false);
    }
  }
}
}  // namespace

void take_device_defaults(toml::table& device, toml::table& defaults, const std::string& name) {
  take_missing(device, defaults, name, true);
}

}  // namespace compass::service
