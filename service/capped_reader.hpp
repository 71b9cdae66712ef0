// A DDS reader whose instance count a peer cannot grow without bound. Cyclone keeps an instance in
// a reader for as long as some writer has it registered, even after every sample was taken, and
// its public API has no reader-side unregister: a writer inventing keys (50,000 command requests
// with distinct client ids) grew compassd by 0.7 KB per key, forever. This reader counts the
// instances it has seen; at `capacity` it takes what is pending and recreates the reader, which
// forgets every instance at once (counted in forgotten_instances()). No RESOURCE_LIMITS on top:
// a full reader makes Cyclone's receive thread retry the delivery in a sleep loop, which stalls
// every other reader and makes deleting the reader wait for the sender to go away. Legitimate
// writers rematch within a discovery round; a command sent in that window is lost like any
// volatile sample (clients retry).
#pragma once

#include <boost/asio/any_io_executor.hpp>
#include <dds/dds.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <unordered_set>

#include "bridge/dds/asio_listener.hpp"
#include "bridge/dds/qos.hpp"
#include "bridge/dds/reader.hpp"

namespace compass::service {

template <class T>
class CappedReader {
 public:
  CappedReader(const dds::Participant& participant, const dds::Topic<T>& topic, dds::Qos qos, std::size_t capacity,
               std::optional<boost::asio::any_io_executor> executor = std::nullopt,
               std::function<void()> on_data = {})
      : participant_(participant), topic_(topic), qos_(std::move(qos)), capacity_(capacity == 0 ? 1 : capacity),
        executor_(std::move(executor)), on_data_(std::move(on_data)) {
    create();
  }

  // Takes every pending sample into f(const T&, const dds_sample_info_t&), then recreates the
  // reader if the instances seen reached the capacity.
  template <class F>
  int64_t take_each(F&& f) {
    const int64_t n = reader_->take_each([&](const T& s, const dds_sample_info_t& si) {
      if (seen_.size() < capacity_) seen_.insert(si.instance_handle);
      f(s, si);
    });
    if (seen_.size() >= capacity_) {
      forgotten_ += seen_.size();
      ++recreated_;
      create();
    }
    return n;
  }

  dds_entity_t handle() const { return reader_->handle(); }
  std::uint64_t forgotten_instances() const { return forgotten_; }
  std::uint64_t recreations() const { return recreated_; }

 private:
  void create() {
    listener_.reset();
    reader_.reset();
    seen_.clear();
    reader_ = std::make_unique<dds::Reader<T>>(participant_, topic_, qos_);
    if (executor_ && on_data_) {
      listener_ = std::make_unique<dds::AsioReaderListener>(reader_->handle(), *executor_, on_data_);
    }
  }

  const dds::Participant& participant_;
  const dds::Topic<T>& topic_;
  dds::Qos qos_;
  std::size_t capacity_;
  std::optional<boost::asio::any_io_executor> executor_;
  std::function<void()> on_data_;
  std::unique_ptr<dds::Reader<T>> reader_;
  std::unique_ptr<dds::AsioReaderListener> listener_;
  std::unordered_set<dds_instance_handle_t> seen_;
  std::uint64_t forgotten_ = 0;
  std::uint64_t recreated_ = 0;
};

}  // namespace compass::service
