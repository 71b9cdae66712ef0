// The --device argument of the clients: which device_ids it selects.
#pragma once

#include <string>

namespace compass::bridge {

// Does device_id match wanted (the id itself, its last path element — the default
// "<hostname>/<name>" — or a name known from DeviceInfo)? An empty wanted matches every device.
inline bool device_matches(const std::string& id, const std::string& wanted, const std::string& known_name) {
  if (wanted.empty() || id == wanted || known_name == wanted) return true;
  return id.size() > wanted.size() && id.compare(id.size() - wanted.size(), wanted.size(), wanted) == 0 &&
         id[id.size() - wanted.size() - 1] == '/';
}

}  // namespace compass::bridge
