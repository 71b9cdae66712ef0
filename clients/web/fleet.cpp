#include "clients/web/fleet.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>

namespace compass::web {

namespace {
// Series stream slots in DeviceView::series_last_us.
enum Stream { kAttitudeDevice, kAttitudeHost, kImu, kMag, kEnv };
}  // namespace

Fleet::Fleet(bridge::BridgeDomain& domain, boost::asio::io_context& io, FleetSettings settings)
    : domain_(domain),
      settings_(settings),
      readers_(domain) {
  auto ex = io.get_executor();
  auto listen = [&](dds_entity_t reader, void (Fleet::*drain)()) {
    listeners_.push_back(std::make_unique<dds::AsioReaderListener>(reader, ex, [this, drain] { (this->*drain)(); }));
  };
  listen(readers_.attitude.handle(), &Fleet::drain_attitude);
  listen(readers_.imu.handle(), &Fleet::drain_imu);
  listen(readers_.mag.handle(), &Fleet::drain_mag);
  listen(readers_.environment.handle(), &Fleet::drain_env);
  listen(readers_.status.handle(), &Fleet::drain_status);
  listen(readers_.info.handle(), &Fleet::drain_info);
  listen(readers_.calibration.handle(), &Fleet::drain_calibration);
  // Samples that arrived before the listeners were set raise no new notification: take them now.
  boost::asio::post(ex, [this] {
    drain_status();
    drain_info();
    drain_calibration();
    drain_attitude();
    drain_imu();
    drain_mag();
    drain_env();
  });
}

Fleet::~Fleet() { listeners_.clear(); }

const DeviceView* Fleet::find(const std::string& id) const {
  const auto it = devices_.find(id);
  return it == devices_.end() ? nullptr : &it->second;
}

DeviceView& Fleet::view(const char* id) {
  auto [it, added] = devices_.try_emplace(id);
  if (added) {
    it->second.device_id = id;
    it->second.first_seen = std::chrono::steady_clock::now();
    spdlog::info("device {} appeared", it->second.device_id);
  }
  return it->second;
}

bool Fleet::due(DeviceView& v, int stream, uint64_t device_time_us) {
  if (!watched_.count(v.device_id)) return false;
  const auto period_us = static_cast<uint64_t>(1e6 / settings_.series_rate_hz);
  uint64_t& last = v.series_last_us[stream];
  // A device time that went backwards is a reboot: start over.
  if (last != 0 && device_time_us >= last && device_time_us - last < period_us) return false;
  last = device_time_us;
  return true;
}

// Every telemetry topic: the newest sample on its device (place() stores it and names the series
// stream), and for a watched device one sample per series period.
template <class T, class Place>
void Fleet::drain_telemetry(dds::Reader<T>& reader, std::vector<T> SeriesBuffer::*series, Place place) {
  const auto now = std::chrono::steady_clock::now();
  reader.take_each([&](const T& s, const dds_sample_info_t& info) {
    if (!info.valid_data) return;
    DeviceView& v = view(s.device_id);
    const int stream = place(v, s);
    v.last_sample = now;
    v.has_sample = true;
    if (due(v, stream, s.device_time_us)) (v.series.*series).push_back(s);
  });
}

void Fleet::drain_attitude() {
  drain_telemetry(readers_.attitude, &SeriesBuffer::attitude, [](DeviceView& v, const compass_msg_Attitude& s) {
    const bool host = s.source == compass_msg_HOST;
    (host ? v.host : v.device) = s;
    return host ? kAttitudeHost : kAttitudeDevice;
  });
}

void Fleet::drain_imu() {
  drain_telemetry(readers_.imu, &SeriesBuffer::imu, [](DeviceView& v, const compass_msg_RawImu& s) {
    v.imu = s;
    return kImu;
  });
}

void Fleet::drain_mag() {
  drain_telemetry(readers_.mag, &SeriesBuffer::mag, [](DeviceView& v, const compass_msg_RawMag& s) {
    v.mag = s;
    return kMag;
  });
}

void Fleet::drain_env() {
  drain_telemetry(readers_.environment, &SeriesBuffer::env, [](DeviceView& v, const compass_msg_Environment& s) {
    v.env = s;
    return kEnv;
  });
}

void Fleet::drain_status() {
  std::vector<std::string> went;
  readers_.status.take_each([&](const compass_msg_DeviceStatus& s, const dds_sample_info_t& info) {
    if (info.valid_data) {
      DeviceView& v = view(s.device_id);
      v.status = s;
      ++v.state_version;
    }
    // Disposed (the daemon removed the device or stopped cleanly) or no writer left (it died):
    // the device is gone. A valid sample can carry that state too when it was still unread.
    if (info.instance_state != DDS_IST_ALIVE) went.emplace_back(s.device_id);
  });
  for (const auto& id : went) remove(id);
}

// A state topic other than the status: the newest sample on its device.
template <class T>
void Fleet::drain_state(dds::Reader<T>& reader, std::optional<T> DeviceView::*newest) {
  reader.take_each([&](const T& s, const dds_sample_info_t& info) {
    if (!info.valid_data) return;
    DeviceView& v = view(s.device_id);
    v.*newest = s;
    ++v.state_version;
  });
}

void Fleet::drain_info() { drain_state(readers_.info, &DeviceView::info); }

void Fleet::drain_calibration() { drain_state(readers_.calibration, &DeviceView::calibration); }

void Fleet::remove(const std::string& id) {
  if (devices_.erase(id) == 0) return;
  spdlog::info("device {} went away", id);
  gone_.push_back(id);
}

void Fleet::expire(SteadyTime now) {
  std::vector<std::string> old;
  for (const auto& [id, v] : devices_) {
    const SteadyTime last = v.has_sample ? v.last_sample : v.first_seen;
    if (!v.status && now - last > settings_.forget_after) old.push_back(id);
  }
  for (const auto& id : old) remove(id);
}

void Fleet::watch(const std::string& id) { ++watched_[id]; }

void Fleet::unwatch(const std::string& id) {
  const auto it = watched_.find(id);
  if (it == watched_.end() || --it->second > 0) return;
  watched_.erase(it);
  // Nobody watches: what was buffered would reach the next watcher stale.
  if (auto d = devices_.find(id); d != devices_.end()) {
    d->second.series = {};
    std::fill(std::begin(d->second.series_last_us), std::end(d->second.series_last_us), 0);
  }
}

std::map<std::string, SeriesBuffer> Fleet::take_series() {
  std::map<std::string, SeriesBuffer> out;
  for (const auto& [id, count] : watched_) {
    const auto it = devices_.find(id);
    if (it == devices_.end() || it->second.series.empty()) continue;
    out[id] = std::move(it->second.series);
    it->second.series = {};
  }
  return out;
}

std::vector<std::string> Fleet::take_gone() {
  std::vector<std::string> out;
  out.swap(gone_);
  return out;
}

}  // namespace compass::web
