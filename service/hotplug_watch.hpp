// Hotplug: the compasses udev names under /dev/compass/by-serial/ (deploy/udev) become devices
// without a configuration edit, like gpsd's hotplug. HotplugWatch follows one directory with
// inotify on the Asio loop: the directory and its parents may not exist yet (udev makes
// /dev/compass/ with the first compass), so it watches the nearest existing ancestor until they
// do. After every change it reports the links present (entries that resolve to an existing file;
// a dangling link counts as gone). hotplug_devices() turns them into devices: each link's name is
// the device name, its settings the defaults; configured devices win, by name or by the device
// their port resolves to.
#pragma once

#include <boost/asio/io_context.hpp>
#include <boost/asio/posix/stream_descriptor.hpp>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "service/config.hpp"

namespace compass::service {

struct HotplugLink {
  std::string name;    // the entry's name: the adapter's serial number under by-serial/
  std::string path;    // directory/name, the port the session opens (stable while the link exists)
  std::string target;  // the canonical device it resolves to (/dev/ttyUSB0)
  bool operator==(const HotplugLink&) const = default;
};

class HotplugWatch {
 public:
  using ChangeFn = std::function<void(const std::vector<HotplugLink>& present)>;
  HotplugWatch(boost::asio::io_context& io, std::string directory, ChangeFn on_change);
  ~HotplugWatch();
  HotplugWatch(const HotplugWatch&) = delete;
  HotplugWatch& operator=(const HotplugWatch&) = delete;

  // Starts watching and reports the links already there; false (with why) when inotify fails.
  bool start(std::string& error);
  void stop();
  const std::vector<HotplugLink>& present() const { return present_; }
  const std::string& directory() const { return directory_; }

 private:
  void watch_path();
  void rescan();
  void read_events();

  boost::asio::posix::stream_descriptor inotify_;
  std::string directory_;
  ChangeFn on_change_;
  std::vector<HotplugLink> present_;
  std::vector<char> buffer_;
  bool stopped_ = false;
  // A read cancelled by stop() completes later on the loop, possibly after this object is gone.
  std::shared_ptr<bool> alive_ = std::make_shared<bool>(true);
};

// The devices for the links present: defaults with name = the link's name, port = its path,
// device_id = "<hostname>/<name>". A link whose name or resolved device a configured device has
// is left out (the configured device wins).
std::vector<DeviceConfig> hotplug_devices(const std::vector<HotplugLink>& present,
                                          const std::vector<DeviceConfig>& configured, const DeviceConfig& defaults,
                                          const std::string& hostname);

}  // namespace compass::service
