// Notices other writers of the instances compassd owns: a sample (or a dispose) for one of our
// device_ids on compass/attitude, raw_imu, raw_mag, environment, device_status or device_info that
// did not come from this participant. The readers ignore local writers (Cyclone never even
// delivers our own 224 Hz streams to them), so the watch costs nothing until someone else writes.
// What it finds is counted per device (DeviceStatus.foreign_writers) and reported for logging;
// compassd never disposes, re-registers or changes anything on a foreign writer's word.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "bridge/bridge_domain.hpp"
#include "service/bounded_map.hpp"
#include "service/capped_reader.hpp"

namespace compass::service {

struct ForeignWriter {
  std::string device_id;
  std::string topic;
  std::string writer_guid;       // hex, empty if the writer left before we looked
  std::string participant_guid;  // hex
  bool disposed = false;         // it disposed or unregistered our instance
};

class ForeignWriterWatch {
 public:
  using IsOwn = std::function<bool(const std::string& device_id)>;
  explicit ForeignWriterWatch(const bridge::BridgeDomain& domain, std::size_t instance_capacity = 512,
                              std::size_t writers_per_device = 64);
  ~ForeignWriterWatch();

  // Takes what arrived; returns the writers not reported before.
  std::vector<ForeignWriter> poll(const IsOwn& own);
  // Distinct foreign writers seen on this device's instances since compassd started.
  std::uint32_t count(const std::string& device_id) const;
  std::uint64_t forgotten_instances() const;

 private:
  struct Topics;
  struct PerDevice {
    std::uint32_t writers = 0;
    std::shared_ptr<BoundedMap<dds_instance_handle_t, bool>> seen;  // publication handles
  };
  void note(const std::string& topic, dds_entity_t reader, const std::string& device_id,
            const dds_sample_info_t& si, std::vector<ForeignWriter>& out);

  std::unique_ptr<Topics> topics_;
  std::size_t writers_per_device_;
  BoundedMap<std::string, PerDevice> devices_;
};

}  // namespace compass::service
