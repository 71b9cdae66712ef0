// A scripted compass on the master side of a pty, driven by the test's io_context: answers
// GET_INFO, SET_RATES, SET_ESTIMATOR and TIME_SYNC like the firmware does and streams RAW_IMU.
// Switches let a test make it silent, NACK a command type, or speak another major version.
#pragma once

#include <time.h>
#include <unistd.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/posix/stream_descriptor.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/write.hpp>
#include <chrono>
#include <memory>
#include <set>
#include <vector>

#include "protocol/codec.hpp"
#include "pty_pair.hpp"
#include "core/estimator.hpp"

namespace compass::test {

class FakeDevice {
 public:
  FakeDevice(boost::asio::io_context& io, int master_fd)
      : stream_(io, dup(master_fd)), timer_(io), boot_(std::chrono::steady_clock::now()) {
    info_.fw_major = 1;
    info_.fw_minor = 2;
    info_.fw_patch = 3;
    info_.boot_counter = 7;
    info_.acc_m_s2_per_count = 9.80665f / 4096.0f;
    info_.gyro_rad_s_per_count = 0.001f;
    info_.mag_ut_per_count = 1.0f / 120.0f;
    info_.imu_temp_c_per_count = 0.01f;
    info_.pressure_pa_per_count = 0.01f;
    info_.baro_temp_c_per_count = 0.01f;
    info_.uart_baud = 230400;
    for (int i = 0; i < 12; ++i) info_.uid[i] = static_cast<std::uint8_t>(0xA0 + i);
    read_more();
  }
  ~FakeDevice() { stop(); }

  void stop() {
    stopped_ = true;
    timer_.cancel();
    boost::system::error_code ec;
    stream_.close(ec);
  }

  // Start streaming RAW_IMU every `period` (and a STATUS every second).
  void stream(std::chrono::milliseconds period) {
    period_ = period;
    arm();
  }

  std::uint32_t now_us() const {
    return static_cast<std::uint32_t>(
        std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - boot_).count());
  }

  bool silent = false;              // answer nothing, send nothing
  bool answer_get_info = true;
  std::uint8_t proto_major = protocol::kProtoMajor;
  std::set<protocol::MessageType> nack_types;   // answered with NACK kBadArgument
  std::set<protocol::MessageType> ignore_types; // not answered at all
  std::vector<protocol::Message> received;      // host → device commands, in order
  std::uint64_t imu_sent = 0;
  std::int16_t device_q[4] = {16384, 0, 0, 0};  // ATTITUDE the device reports (Q14, w x y z)
  protocol::DeviceInfo info_{};

  void send(protocol::Message m, std::uint8_t flags = 0) {
    if (silent || stopped_) return;
    m.header.proto_major = proto_major;
    m.header.proto_minor = 0;
    m.header.flags = flags | (first_ ? protocol::kHeaderFlagSeqRestart : 0);
    m.header.seq = seq_++;
    if (m.header.t_dev_us == 0) m.header.t_dev_us = now_us();
    first_ = false;
    auto buf = std::make_shared<std::vector<std::uint8_t>>(protocol::kMaxWireSize);
    buf->resize(protocol::encode_frame(m, buf->data(), buf->size()));
    boost::asio::async_write(stream_, boost::asio::buffer(*buf), [buf](const boost::system::error_code&, std::size_t) {});
  }

 private:
  void read_more() {
    stream_.async_read_some(boost::asio::buffer(rx_), [this](const boost::system::error_code& ec, std::size_t n) {
      if (ec || stopped_) return;
      decoder_.feed(rx_, n, [this](const protocol::Message& m) { on_command(m); });
      read_more();
    });
  }

  void on_command(const protocol::Message& m) {
    received.push_back(m);
    if (silent || ignore_types.count(m.type())) return;
    using protocol::MessageType;
    if (m.type() == MessageType::kGetInfo) {
      if (!answer_get_info) return;
      send(protocol::make_message(info_), protocol::kHeaderFlagReply);
      return;
    }
    if (m.type() == MessageType::kTimeSync) {
      protocol::TimeSyncReply r{};
      r.host_time_us = m.get<protocol::TimeSync>()->host_time_us;
      r.device_rx_us = now_us();
      r.device_tx_us = now_us();
      send(protocol::make_message(r), protocol::kHeaderFlagReply);
      return;
    }
    if (nack_types.count(m.type())) {
      protocol::Nack nack{m.header.seq, m.type(), protocol::ResultCode::kBadArgument};
      send(protocol::make_message(nack), protocol::kHeaderFlagReply);
      return;
    }
    if (m.type() == MessageType::kSetRates) info_.rates = m.get<protocol::SetRates>()->rates;
    protocol::Ack ack{m.header.seq, m.type(), protocol::ResultCode::kOk};
    send(protocol::make_message(ack), protocol::kHeaderFlagReply);
  }

  void arm() {
    timer_.expires_after(period_);
    timer_.async_wait([this](const boost::system::error_code& ec) {
      if (ec || stopped_) return;
      // Flat and still, facing magnetic north: g on +z, the field north and down.
      protocol::RawImu imu{};
      imu.acc_counts[2] = 4096;
      if (!silent) {
        const std::uint32_t t = now_us();
        send(protocol::make_message(imu, t));
        ++imu_sent;
        if (imu_sent % 2 == 0) {
          protocol::RawMag mag{};
          mag.mag_counts[1] = 2400;   // 20 µT north
          mag.mag_counts[2] = -4800;  // 40 µT down
          mag.status = protocol::kMagStatusDataReady;
          send(protocol::make_message(mag, t));
          protocol::Attitude att{};
          for (int i = 0; i < 4; ++i) att.q_counts[i] = device_q[i];
          att.estimator_id = compass::core::EstimatorId::kAhrs;
          att.heading_accuracy_counts = 100;
          send(protocol::make_message(att, t));
        }
        if (imu_sent % 50 == 1) {
          protocol::Status st{};
          st.uptime_us = t;
          st.sensor_health = protocol::kHealthImuOk | protocol::kHealthMagOk | protocol::kHealthBaroOk;
          send(protocol::make_message(st, t));
        }
      }
      arm();
    });
  }

  boost::asio::posix::stream_descriptor stream_;
  boost::asio::steady_timer timer_;
  std::chrono::steady_clock::time_point boot_;
  std::chrono::milliseconds period_{10};
  protocol::Decoder decoder_;
  std::uint8_t rx_[1024];
  std::uint16_t seq_ = 0;
  bool first_ = true;
  bool stopped_ = false;
};

// A fake compass on the master side of a pty of its own; the daemon opens pty.slave_path().
struct PtyDevice {
  explicit PtyDevice(boost::asio::io_context& io) : dev(io, pty.master()) {}
  PtyPair pty;
  FakeDevice dev;
};

}  // namespace compass::test
