// The daemon's side of hotplug: the watch on [hotplug] directory and the devices made from its
// links (service/hotplug_watch.hpp), started and stopped like configured ones.
#include <spdlog/spdlog.h>

#include <algorithm>

#include "service/daemon.hpp"

namespace compass::service {

void Daemon::start_hotplug() {
  if (!config_.hotplug.enabled || hotplug_) return;
  hotplug_ = std::make_unique<HotplugWatch>(io_, config_.hotplug.directory,
                                            [this](const std::vector<HotplugLink>&) { apply_hotplug(); });
  std::string error;
  if (!hotplug_->start(error)) {
    spdlog::error("hotplug: cannot watch {}: {}; only configured devices run", config_.hotplug.directory, error);
    hotplug_.reset();
    return;
  }
  spdlog::info("hotplug: watching {}", config_.hotplug.directory);
}

void Daemon::apply_hotplug() {
  if (stopped_) return;
  std::vector<DeviceConfig> next;
  if (hotplug_) {
    std::vector<DeviceConfig> taken = config_.devices;
    taken.insert(taken.end(), extra_devices_.begin(), extra_devices_.end());
    // Each link's settings as for any device appearing at run time: a [[device]] of its name without
    // a port, else [device_defaults], else the built-in defaults.
    for (const auto& link : hotplug_devices(hotplug_->present(), taken, DeviceConfig{}, options_.hostname)) {
      std::vector<std::string> errors;
      if (auto d = appearing_device(config_, link.name, link.port, options_.hostname, errors)) {
        next.push_back(std::move(*d));
      } else {
        for (const auto& e : errors) spdlog::error("hotplug: {}: {}", link.port, e);
      }
    }
  }
  auto find = [](const std::vector<DeviceConfig>& v, const std::string& name) {
    return std::find_if(v.begin(), v.end(), [&](const DeviceConfig& d) { return d.name == name; });
  };
  for (const auto& old : hotplug_devices_) {
    const auto it = find(next, old.name);
    if (it != next.end() && *it == old) continue;
    const auto running = devices_.find(old.name);
    // Only a session this hotplug started (a configured device of that name may have taken over).
    if (running != devices_.end() && running->second.session->config() == old) {
      spdlog::info("hotplug: {} went", old.port);
      stop_device(old.name);
    }
  }
  for (const auto& d : next) {
    if (devices_.count(d.name)) continue;
    spdlog::info("hotplug: compass {} on {}", d.name, d.port);
    start_device(d);
  }
  hotplug_devices_ = std::move(next);
}

}  // namespace compass::service
