#include "dds_feed.hpp"

#include "bridge/bridge_domain.hpp"
#include "bridge/dds/waitset.hpp"
#include "clients/fleet_readers/fleet_readers.hpp"

#include <chrono>
#include <cstring>

namespace compass::top {

namespace {

// Samples are taken in batches, kBatchPeriod apart at most once data flows (the readers hold
// what arrives meanwhile).
constexpr std::chrono::milliseconds kBatchPeriod{50};

bool alive(const dds_sample_info_t& info) { return info.valid_data && info.instance_state == DDS_IST_ALIVE; }

// One batch into the model (its lock held).
struct ModelSink {
  FleetModel& model;
  Clock::time_point now;

  void on_sample(const compass_msg_DeviceStatus& s, const dds_sample_info_t& info) {
    if (info.instance_state != DDS_IST_ALIVE) {
      model.on_gone_locked(std::string(s.device_id, strnlen(s.device_id, sizeof s.device_id)));
    } else if (info.valid_data) {
      model.on_status_locked(s, now);
    }
  }
  void on_sample(const compass_msg_DeviceInfo& s, const dds_sample_info_t& info) {
    if (alive(info)) model.on_info_locked(s, now);
  }
  void on_sample(const compass_msg_Calibration&, const dds_sample_info_t&) {}  // not shown
  void on_sample(const compass_msg_Attitude& s, const dds_sample_info_t& info) {
    if (alive(info)) model.on_attitude_locked(s, now);
  }
  void on_sample(const compass_msg_Environment& s, const dds_sample_info_t& info) {
    if (alive(info)) model.on_environment_locked(s, now);
  }
  void on_sample(const compass_msg_RawImu& s, const dds_sample_info_t& info) {
    if (alive(info)) model.on_imu_locked(s, now);
  }
  void on_sample(const compass_msg_RawMag& s, const dds_sample_info_t& info) {
    if (alive(info)) model.on_mag_locked(s, now);
  }
};

}  // namespace

struct DdsFeed::Readers {
  explicit Readers(dds_domainid_t domain)
      : domain_(bridge::BridgeDomainSettings{.domain_id = domain, .cyclone_config = {}}),
        fleet(domain_),
        waitset(domain_.participant()) {
    dds_attach_t id = 0;
    for (dds_entity_t r : fleet.handles()) waitset.attach_reader(r, id++);
  }

  bridge::BridgeDomain domain_;
  fleet::FleetReaders fleet;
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
      ModelSink sink{model_, Clock::now()};
      r.fleet.take_all(sink);
    }
    batches_.fetch_add(1);
    // Let samples gather: one batch per period costs far less than a wake-up per sample.
    std::this_thread::sleep_for(kBatchPeriod);
  }
}

}  // namespace compass::top
