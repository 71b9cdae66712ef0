// Other daemons' device names, bounded and expiring.
#include "service/peer_device_names.hpp"

namespace compass::service {

void PeerDeviceNames::seen(const std::string& name, const std::string& publisher, Clock::time_point now) {
  if (name.empty()) return;
  names_.touch(name + '\n' + publisher) = now;
}

bool PeerDeviceNames::taken_elsewhere(const std::string& name, Clock::time_point now) const {
  bool taken = false;
  const std::string prefix = name + '\n';
  names_.for_each([&](const std::string& key, const Clock::time_point& last) {
    if (!taken && key.compare(0, prefix.size(), prefix) == 0 && now - last <= lifetime_) taken = true;
  });
  return taken;
}

}  // namespace compass::service
