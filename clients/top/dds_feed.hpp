// compass-top's DDS side: one reader per compass topic and a thread of its own that takes what
// arrived, in batches, into the FleetModel. Instances that go away (a daemon stopped, died or
// removed a device) take their device out of the model.
#pragma once

#include "fleet_model.hpp"

#include <dds/dds.h>

#include <atomic>
#include <memory>
#include <thread>

namespace compass::top {

class DdsFeed {
 public:
  // Creates the participant and readers (throws on a DDS error) and starts the thread.
  DdsFeed(dds_domainid_t domain, FleetModel& model);
  ~DdsFeed();
  DdsFeed(const DdsFeed&) = delete;
  DdsFeed& operator=(const DdsFeed&) = delete;

  // Batches taken so far (a --once run waits for the first one after start).
  uint64_t batches() const { return batches_.load(); }

 private:
  struct Readers;
  void run();

  FleetModel& model_;
  std::unique_ptr<Readers> readers_;
  std::atomic<bool> stop_{false};
  std::atomic<uint64_t> batches_{0};
  std::thread thread_;
};

}  // namespace compass::top
