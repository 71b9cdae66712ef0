#include "dds_feed.hpp"

#include "bridge/bridge_domain.hpp"
#include "bridge/dds/reader.hpp"
#include "bridge/dds/waitset.hpp"
#include "bridge/qos_profiles.hpp"

#include <chrono>
#include <cstring>

namespace compass::top {

namespace {

namespace qp = bridge::qos_profiles;

// Samples are taken in batches (kBatchPeriod apart at most once data flows), so a reader must hold
// what arrives meanwhile: the raw IMU at 224 Hz brings 12 per 50 ms.
constexpr std::chrono::milliseconds kBatchPeriod{50};
constexpr int kTelemetryDepth = 64;

dds::Qos top_telemetry_reader() {
  dds::Qos q = qp::telemetry_reader();
  q.keep_last(kTelemetryDepth);
  return q;
}

bool alive(const dds_sample_info_t& info) { return info.valid_data && info.instance_state == DDS_IST_ALIVE; }

}  // namespace

struct DdsFeed::Readers {
  explicit Readers(dds_domainid_t domain)
      : domain_(settings(domain)),
        status(domain_.participant(), domain_.device_status(), qp::state_reader()),
        info(domain_.participant(), domain_.device_info(), qp::state_reader()),
        attitude(domain_.participant(), domain_.attitude(), top_telemetry_reader()),
        environment(domain_.participant(), domain_.environment(), top_telemetry_reader()),
        imu(domain_.participant(), domain_.raw_imu(), top_telemetry_reader()),
        mag(domain_.participant(), domain_.raw_mag(), top_telemetry_reader()),
        waitset(domain_.participant()) {
    dds_attach_t id = 0;
    for (dds_entity_t r : {status.handle(), info.handle(), attitude.handle(), environment.handle(), imu.handle(),
                           mag.handle()})
      waitset.attach_reader(r, id++);
  }
  static bridge::BridgeDomainSettings settings(dds_domainid_t domain) {
    bridge::BridgeDomainSettings s;
    s.domain_id = domain;
    return s;
  }

  bridge::BridgeDomain domain_;
  dds::Reader<compass_msg_DeviceStatus> status;
  dds::Reader<compass_msg_DeviceInfo> info;
  dds::Reader<compass_msg_Attitude> attitude;
  dds::Reader<compass_msg_Environment> environment;
  dds::Reader<compass_msg_RawImu> imu;
  dds::Reader<compass_msg_RawMag> mag;
  dds::WaitSet waitset;
};

DdsFeed::DdsFeed(dds_domainid_t domain, FleetModel& model)
    : model_(model), readers_(std::make_unique<Readers>(domain)), thread_([this] { run(); }) {}

DdsFeed::~DdsFeed() {
  stop_.store(true);
  readers_->waitset.wake();
  thread_.join();
}

void DdsFeed::run() {
  Readers& r = *readers_;
  while (!stop_.load()) {
    r.waitset.wait(std::chrono::milliseconds(200));
    if (stop_.load()) break;
    {
      auto lock = model_.lock();
      const Clock::time_point now = Clock::now();
      // Status first: a device whose status instance went away is gone, and its telemetry still
      // queued here belongs to instances that are no longer alive either.
      r.status.take_each([&](const compass_msg_DeviceStatus& s, const dds_sample_info_t& info) {
        if (info.instance_state != DDS_IST_ALIVE) {
          model_.on_gone_locked(std::string(s.device_id, strnlen(s.device_id, sizeof s.device_id)));
        } else if (info.valid_data) {
          model_.on_status_locked(s, now);
        }
      });
      r.info.take_each([&](const compass_msg_DeviceInfo& s, const dds_sample_info_t& info) {
        if (alive(info)) model_.on_info_locked(s, now);
      });
      r.attitude.take_each([&](const compass_msg_Attitude& s, const dds_sample_info_t& info) {
        if (alive(info)) model_.on_attitude_locked(s, now);
      });
      r.environment.take_each([&](const compass_msg_Environment& s, const dds_sample_info_t& info) {
        if (alive(info)) model_.on_environment_locked(s, now);
      });
      r.imu.take_each([&](const compass_msg_RawImu& s, const dds_sample_info_t& info) {
        if (alive(info)) model_.on_imu_locked(s, now);
      });
      r.mag.take_each([&](const compass_msg_RawMag& s, const dds_sample_info_t& info) {
        if (alive(info)) model_.on_mag_locked(s, now);
      });
    }
    batches_.fetch_add(1);
    // Let samples gather: one batch per period costs far less than a wake-up per sample.
    std::this_thread::sleep_for(kBatchPeriod);
  }
}

}  // namespace compass::top
