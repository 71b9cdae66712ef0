#include "service/hotplug_watch.hpp"

#include <spdlog/spdlog.h>
#include <sys/inotify.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>

namespace compass::service {

namespace fs = std::filesystem;
namespace asio = boost::asio;

namespace {
constexpr uint32_t kDirectoryEvents = IN_CREATE | IN_DELETE | IN_MOVED_FROM | IN_MOVED_TO | IN_ATTRIB |
                                      IN_DELETE_SELF | IN_MOVE_SELF | IN_ONLYDIR;

std::string canonical_or_self(const std::string& path) {
  std::error_code ec;
  const fs::path c = fs::canonical(path, ec);
  return ec ? path : c.string();
}
}  // namespace

HotplugWatch::HotplugWatch(asio::io_context& io, std::string directory, ChangeFn on_change)
    : inotify_(io), directory_(std::move(directory)), on_change_(std::move(on_change)), buffer_(16 * 1024) {}

HotplugWatch::~HotplugWatch() {
  *alive_ = false;
  stop();
}

bool HotplugWatch::start(std::string& error) {
  const int fd = inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
  if (fd < 0) {
    error = std::string("inotify_init1: ") + std::strerror(errno);
    return false;
  }
  inotify_.assign(fd);
  stopped_ = false;
  watch_path();
  rescan();
  read_events();
  return true;
}

void HotplugWatch::stop() {
  stopped_ = true;
  boost::system::error_code ec;
  inotify_.close(ec);
}

// Watches the directory and every existing ancestor up to the root: a missing component shows up
// as a creation in its parent, and each event re-runs this, so the watch moves down as udev creates
// /dev/compass and then by-serial. inotify_add_watch on a watched path returns its existing watch.
void HotplugWatch::watch_path() {
  for (fs::path p = directory_; !p.empty(); p = p.parent_path()) {
    std::error_code ec;
    if (fs::is_directory(p, ec)) {
      (void)inotify_add_watch(inotify_.native_handle(), p.c_str(), kDirectoryEvents);
    }
    if (p == p.parent_path()) break;
  }
}

void HotplugWatch::rescan() {
  std::vector<HotplugLink> now;
  std::error_code ec;
  for (fs::directory_iterator it(directory_, ec), end; !ec && it != end; it.increment(ec)) {
    std::error_code exists_ec;
    if (!fs::exists(it->path(), exists_ec)) continue;  // dangling: the device is gone
    now.push_back({it->path().filename().string(), it->path().string(), canonical_or_self(it->path().string())});
  }
  std::sort(now.begin(), now.end(), [](const HotplugLink& a, const HotplugLink& b) { return a.name < b.name; });
  if (now == present_) return;
  present_ = std::move(now);
  if (on_change_) on_change_(present_);
}

void HotplugWatch::read_events() {
  inotify_.async_read_some(asio::buffer(buffer_), [this, alive = alive_](const boost::system::error_code& ec,
                                                                         std::size_t) {
    if (!*alive || stopped_ || ec == asio::error::operation_aborted) return;
    if (ec) {
      spdlog::error("hotplug: reading inotify events on {} failed ({}); hotplug stops", directory_, ec.message());
      return;
    }
    // Which entry changed does not matter: the directory is small, so it is listed again.
    watch_path();
    rescan();
    read_events();
  });
}

std::vector<DeviceConfig> hotplug_devices(const std::vector<HotplugLink>& present,
                                          const std::vector<DeviceConfig>& configured, const DeviceConfig& defaults,
                                          const std::string& hostname) {
  std::vector<DeviceConfig> out;
  for (const auto& link : present) {
    const auto taken = std::find_if(configured.begin(), configured.end(), [&](const DeviceConfig& c) {
      return c.name == link.name || (c.port_kind == PortKind::kTty && canonical_or_self(c.port) == link.target);
    });
    if (taken != configured.end()) {
      spdlog::debug("hotplug: {} is configured as device {}", link.path, taken->name);
      continue;
    }
    DeviceConfig d = defaults;
    d.name = link.name;
    d.port = link.path;
    d.port_kind = PortKind::kTty;
    d.device_id = hostname + "/" + link.name;
    out.push_back(std::move(d));
  }
  return out;
}

}  // namespace compass::service
