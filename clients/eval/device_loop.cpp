#include "device_loop.hpp"

#include <cmath>
#include <deque>
#include <vector>

#include "core/bus/byte_transport.hpp"
#include "core/device/device.hpp"
#include "core/device/flash_ab_storage.hpp"
#include "core/device/sim_flash.hpp"
#include "protocol/codec.hpp"
#include "protocol/time_unwrap.hpp"
#include "sim/sim_compass.hpp"
#include "sim/sim_time.hpp"

namespace compass::eval {
namespace {

// The serial link without a line-rate model: the firmware keeps its stream within its configured
// baud itself; here every frame arrives at once (no transport latency in the figures).
class LoopbackLink final : public core::bus::ByteTransport {
 public:
  std::size_t read(std::uint8_t* out, std::size_t capacity) override {
    std::size_t n = 0;
    while (n < capacity && !rx_.empty()) {
      out[n++] = rx_.front();
      rx_.pop_front();
    }
    return n;
  }
  std::size_t write_space() override { return 4096; }
  std::size_t write(const std::uint8_t* data, std::size_t size) override {
    tx_.insert(tx_.end(), data, data + size);
    return size;
  }
  void push_rx(const std::uint8_t* data, std::size_t size) { rx_.insert(rx_.end(), data, data + size); }
  bool rx_pending() const { return !rx_.empty(); }
  std::vector<std::uint8_t>& tx() { return tx_; }

 private:
  std::deque<std::uint8_t> rx_;
  std::vector<std::uint8_t> tx_;
};

}  // namespace

bool run_device_simulation(const SimRunSettings& rs, const std::optional<protocol::CalibrationModel>& calibration,
                           const std::function<void(const SimImu&)>& on_imu,
                           const std::function<void(const SimMag&)>& on_mag,
                           const std::function<void(const DeviceAttitude&)>& on_attitude, DeviceLoopCounters* counters,
                           std::string& error) {
  sim::SimClock clock(0.0);  // no crystal drift: device time is true time, truth lines up exactly
  sim::SimCompassSettings cs;
  cs.profile = rs.profile;
  cs.seed = rs.seed;
  cs.environment = rs.environment;
  cs.errors = rs.errors;
  sim::SimCompass unit(cs, clock);
  LoopbackLink link;
  core::device::SimFlash flash(&clock);
  core::device::FlashAbStorage storage(flash);
  core::device::DeviceIdentity identity{};
  identity.uart_baud = 230400;
  core::device::Device device(unit.bus(), clock, link, storage, identity);
  device.init();

  DeviceLoopCounters local{};
  DeviceLoopCounters& c = counters ? *counters : local;
  protocol::Decoder decoder;
  protocol::Encoder encoder;
  bool have_info = false;
  double acc_per_count = 0, gyro_per_count = 0, mag_per_count = 0, imu_temp_per_count = 0;
  protocol::DeviceTimeUnwrapper unwrapper;  // as the receivers unwrap the 32-bit header time
  auto truth_at = [&](std::uint64_t t_us) { return to_sim_truth(unit.world().at(double(t_us) * 1e-6)); };
  auto sink = [&](const protocol::Message& m) {
    ++c.frames_ok;
    const std::uint64_t t = unwrapper.unwrap(m.header.t_dev_us);
    if (const auto* di = m.get<protocol::DeviceInfo>()) {
      acc_per_count = di->acc_m_s2_per_count;
      gyro_per_count = di->gyro_rad_s_per_count;
      mag_per_count = di->mag_ut_per_count;
      imu_temp_per_count = di->imu_temp_c_per_count;
      have_info = true;
      c.calibration_id_reported = di->calibration_id;
    } else if (const auto* ri = m.get<protocol::RawImu>()) {
      if (!have_info) return;
      SimImu s;
      s.t_dev_us = t;
      for (int i = 0; i < 3; ++i) {
        s.acc_m_s2[i] = ri->acc_counts[i] * acc_per_count;
        s.gyro_rad_s[i] = ri->gyro_counts[i] * gyro_per_count;
      }
      s.temperature_c = imu_temp_per_count > 0 ? ri->temp_counts * imu_temp_per_count : NAN;
      s.saturated = ri->saturation != 0;
      s.truth = truth_at(t);
      ++c.raw_imu;
      on_imu(s);
    } else if (const auto* rm = m.get<protocol::RawMag>()) {
      if (!have_info) return;
      SimMag s;
      s.t_dev_us = t;
      for (int i = 0; i < 3; ++i) s.mag_ut[i] = rm->mag_counts[i] * mag_per_count;
      s.overflow = (rm->status & protocol::kMagStatusOverflow) != 0;
      s.truth = truth_at(t);
      ++c.raw_mag;
      on_mag(s);
    } else if (const auto* at = m.get<protocol::Attitude>()) {
      DeviceAttitude a;
      a.t_dev_us = t;
      double n = 0;
      for (int i = 0; i < 4; ++i) {
        a.q_body_to_magnetic_enu[i] = at->q_counts[i] / double(protocol::kQuatCountsPerUnit);
        n += a.q_body_to_magnetic_enu[i] * a.q_body_to_magnetic_enu[i];
      }
      n = std::sqrt(n);
      for (double& v : a.q_body_to_magnetic_enu) v /= n > 0 ? n : 1;
      a.flags = at->flags;
      a.truth = truth_at(t);
      ++c.attitude;
      if (on_attitude) on_attitude(a);
    } else if (const auto* cal = m.get<protocol::Calibration>()) {
      c.calibration_id_reported = cal->model.calibration_id;
    } else if (m.get<protocol::Ack>()) {
      ++c.acks;
    } else if (m.get<protocol::Nack>()) {
      ++c.nacks;
    }
  };

  if (calibration) {
    protocol::SetCalibration sc{};
    sc.model = *calibration;
    std::uint8_t frame[protocol::kMaxWireSize];
    const std::size_t n = encoder.encode(sc, 0, frame, sizeof frame);
    link.push_rx(frame, n);
  }
  const std::uint64_t end_ns = std::uint64_t(rs.duration_s * 1e9);
  while (clock.true_ns() < end_ns) {
    std::uint64_t due = link.rx_pending() ? clock.true_ns() : clock.true_ns_at_device_us(device.next_due_us());
    if (due >= end_ns) break;
    if (due > clock.true_ns()) clock.advance_to_true_ns(due);
    const std::uint64_t before = clock.true_ns();
    device.poll();
    if (clock.true_ns() == before) clock.spend_ns(1000);  // a poll takes time on the MCU too
    if (!link.tx().empty()) {
      decoder.feed(link.tx().data(), link.tx().size(), sink);
      link.tx().clear();
    }
  }
  c.crc_errors = decoder.counters().crc_errors;
  if (!have_info) {
    error = "the simulated device never sent DEVICE_INFO";
    return false;
  }
  return true;
}

}  // namespace compass::eval
