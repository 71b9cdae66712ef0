// Readers of our own topics that only foreign writers reach.
#include "service/foreign_writer_watch.hpp"

#include "bridge/topic_names.hpp"
#include "service/command_guard.hpp"

namespace compass::service {

namespace {
dds::Qos foreign_reader_qos() {
  dds::Qos q;
  q.best_effort().keep_last(1).volatile_durability();
  dds_qset_ignorelocal(q.get(), DDS_IGNORELOCAL_PARTICIPANT);
  return q;
}
}  // namespace

struct ForeignWriterWatch::Topics {
  Topics(const bridge::BridgeDomain& d, std::size_t cap)
      : attitude(d.participant(), d.attitude(), foreign_reader_qos(), cap),
        raw_imu(d.participant(), d.raw_imu(), foreign_reader_qos(), cap),
        raw_mag(d.participant(), d.raw_mag(), foreign_reader_qos(), cap),
        environment(d.participant(), d.environment(), foreign_reader_qos(), cap),
        status(d.participant(), d.device_status(), foreign_reader_qos(), cap),
        info(d.participant(), d.device_info(), foreign_reader_qos(), cap) {}
  CappedReader<compass_msg_Attitude> attitude;
  CappedReader<compass_msg_RawImu> raw_imu;
  CappedReader<compass_msg_RawMag> raw_mag;
  CappedReader<compass_msg_Environment> environment;
  CappedReader<compass_msg_DeviceStatus> status;
  CappedReader<compass_msg_DeviceInfo> info;
};

ForeignWriterWatch::ForeignWriterWatch(const bridge::BridgeDomain& domain, std::size_t instance_capacity,
                                       std::size_t writers_per_device)
    : topics_(std::make_unique<Topics>(domain, instance_capacity)), writers_per_device_(writers_per_device),
      devices_(256) {}

ForeignWriterWatch::~ForeignWriterWatch() = default;

void ForeignWriterWatch::note(const std::string& topic, dds_entity_t reader, const std::string& device_id,
                              const dds_sample_info_t& si, std::vector<ForeignWriter>& out) {
  bool fresh = false;
  PerDevice& dev = devices_.touch(device_id, &fresh);
  if (fresh) dev.seen = std::make_shared<BoundedMap<dds_instance_handle_t, bool>>(writers_per_device_);
  bool new_writer = false;
  dev.seen->touch(si.publication_handle, &new_writer);
  if (!new_writer) return;
  ++dev.writers;
  const WriterIdentity who = writer_identity(reader, si.publication_handle);
  out.push_back({device_id, topic, who.writer_guid, who.participant_guid, !si.valid_data});
}

std::vector<ForeignWriter> ForeignWriterWatch::poll(const IsOwn& own) {
  std::vector<ForeignWriter> out;
  auto scan = [&](auto& reader, const char* topic) {
    const dds_entity_t h = reader.handle();
    reader.take_each([&](const auto& s, const dds_sample_info_t& si) {
      if (own(s.device_id)) note(topic, h, s.device_id, si, out);
    });
  };
  scan(topics_->attitude, bridge::topic_names::kAttitude);
  scan(topics_->raw_imu, bridge::topic_names::kRawImu);
  scan(topics_->raw_mag, bridge::topic_names::kRawMag);
  scan(topics_->environment, bridge::topic_names::kEnvironment);
  scan(topics_->status, bridge::topic_names::kDeviceStatus);
  scan(topics_->info, bridge::topic_names::kDeviceInfo);
  return out;
}

std::uint32_t ForeignWriterWatch::count(const std::string& device_id) const {
  const PerDevice* d = devices_.find(device_id);
  return d == nullptr ? 0 : d->writers;
}

std::uint64_t ForeignWriterWatch::forgotten_instances() const {
  return topics_->attitude.forgotten_instances() + topics_->raw_imu.forgotten_instances() +
         topics_->raw_mag.forgotten_instances() + topics_->environment.forgotten_instances() +
         topics_->status.forgotten_instances() + topics_->info.forgotten_instances();
}

}  // namespace compass::service
