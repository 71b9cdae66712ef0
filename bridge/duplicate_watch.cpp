#include "bridge/duplicate_watch.hpp"

#include "bridge/qos_profiles.hpp"

#include <algorithm>

namespace compass::bridge {

DuplicateIdWatch::DuplicateIdWatch(const BridgeDomain& domain, std::string own_publisher,
                                   std::chrono::nanoseconds claim_lifetime)
    : own_publisher_(std::move(own_publisher)),
      lifetime_(claim_lifetime),
      reader_(std::make_unique<dds::Reader<compass_msg_DeviceInfo>>(domain.participant(), domain.device_info(),
                                                                    qos_profiles::state_reader())) {}

DuplicateIdWatch::DuplicateIdWatch(std::string own_publisher, std::chrono::nanoseconds claim_lifetime)
    : own_publisher_(std::move(own_publisher)), lifetime_(claim_lifetime) {}

void DuplicateIdWatch::set_own_devices(std::set<std::string> device_ids) {
  own_ = std::move(device_ids);
  std::erase_if(claims_, [&](const auto& entry) { return !own_.contains(entry.first); });
}

bool DuplicateIdWatch::live(const Claim& c, int64_t now_ns) const {
  return lifetime_ == std::chrono::nanoseconds::max() || now_ns - c.last_seen_ns <= lifetime_.count();
}

std::optional<DuplicateClaim> DuplicateIdWatch::observe(const compass_msg_DeviceInfo& s, dds_instance_handle_t writer,
                                                        int64_t now_ns) {
  const std::string publisher = s.publisher;
  if (publisher == own_publisher_) return std::nullopt;
  const std::string id = s.device_id;
  if (!own_.contains(id)) return std::nullopt;
  auto& by_publisher = claims_[id];
  auto it = by_publisher.find(publisher);
  const bool is_new = it == by_publisher.end() || !live(it->second, now_ns);
  if (it == by_publisher.end() && by_publisher.size() >= kMaxPublishersPerDevice) {
    by_publisher.erase(std::min_element(by_publisher.begin(), by_publisher.end(), [](const auto& a, const auto& b) {
      return a.second.last_seen_ns < b.second.last_seen_ns;
    }));
  }
  by_publisher[publisher] = Claim{s.port, now_ns, writer};
  if (!is_new) return std::nullopt;
  return DuplicateClaim{id, publisher, s.port};
}

void DuplicateIdWatch::forget_unmatched(dds_entity_t reader) {
  std::vector<dds_instance_handle_t> handles(64);
  dds_return_t n = dds_get_matched_publications(reader, handles.data(), handles.size());
  if (n > static_cast<dds_return_t>(handles.size())) {
    handles.resize(static_cast<std::size_t>(n));
    n = dds_get_matched_publications(reader, handles.data(), handles.size());
  }
  if (n < 0) return;  // cannot tell: keep every claim
  handles.resize(std::min(handles.size(), static_cast<std::size_t>(n)));
  const std::set<dds_instance_handle_t> matched(handles.begin(), handles.end());
  for (auto& [id, by_publisher] : claims_)
    std::erase_if(by_publisher, [&](const auto& entry) { return !matched.contains(entry.second.writer); });
}

std::vector<DuplicateClaim> DuplicateIdWatch::poll(int64_t now_ns) {
  std::vector<DuplicateClaim> fresh;
  if (!reader_) return fresh;
  reader_->take_each([&](const compass_msg_DeviceInfo& s, const dds_sample_info_t& info) {
    if (!info.valid_data) return;
    if (auto claim = observe(s, info.publication_handle, now_ns)) fresh.push_back(std::move(*claim));
  });
  return fresh;
}

bool DuplicateIdWatch::claimed_elsewhere(const std::string& device_id, int64_t now_ns) const {
  const auto it = claims_.find(device_id);
  if (it == claims_.end()) return false;
  for (const auto& [publisher, claim] : it->second)
    if (live(claim, now_ns)) return true;
  return false;
}

}  // namespace compass::bridge
