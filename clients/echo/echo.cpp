#include "echo.hpp"

#include "bridge/bridge_domain.hpp"
#include "bridge/dds/reader.hpp"
#include "bridge/dds/waitset.hpp"
#include "bridge/device_filter.hpp"
#include "bridge/qos_profiles.hpp"
#include "bridge/sample_format.hpp"

#include <chrono>
#include <deque>
#include <map>
#include <memory>

namespace compass::echo {

namespace qp = bridge::qos_profiles;

const std::vector<std::string>& topic_choices() {
  static const std::vector<std::string> names = {"attitude",      "raw_imu",       "raw_mag",    "environment",
                                                 "device_info",   "device_status", "calibration"};
  return names;
}

bool device_matches(const std::string& id, const std::string& wanted, const std::string& known_name) {
  return bridge::device_matches(id, wanted, known_name);
}

namespace {

class Printer {
 public:
  Printer(const EchoOptions& o, std::FILE* out) : o_(o), out_(out) {}

  std::map<std::string, std::string> names;  // device_id -> device_name, from DeviceInfo

  // Prints a sample that passed the device filter; returns false when the count is reached.
  template <class T>
  void print(const std::string& topic, const T& s) {
    if (o_.count && printed_ >= *o_.count) return;
    if (o_.json) {
      const std::string line = bridge::json_line(bridge::to_json(s, o_.all ? topic.c_str() : nullptr)) + "\n";
      std::fwrite(line.data(), 1, line.size(), out_);
    } else {
      std::string text = o_.all ? "topic: " + topic + "\n" : std::string();
      text += bridge::to_text(s);
      std::fwrite(text.data(), 1, text.size(), out_);
    }
    std::fflush(out_);
    ++printed_;
  }
  bool done() const { return o_.count && printed_ >= *o_.count; }
  uint64_t printed() const { return printed_; }
  const EchoOptions& options() const { return o_; }

 private:
  const EchoOptions& o_;
  std::FILE* out_;
  uint64_t printed_ = 0;
};

struct Subscription {
  virtual ~Subscription() = default;
  virtual dds_entity_t handle() const = 0;
  virtual void drain(Printer& p) = 0;
};

template <class T>
class TopicSubscription : public Subscription {
 public:
  TopicSubscription(const bridge::BridgeDomain& d, const dds::Topic<T>& topic, const dds::Qos& qos, std::string name,
                    bool print)
      : reader_(d.participant(), topic, qos), name_(std::move(name)), print_(print) {}
  dds_entity_t handle() const override { return reader_.handle(); }
  void drain(Printer& p) override {
    // Samples of devices whose name is not known yet wait for their DeviceInfo (which may be
    // matched a moment after this topic): --device NAME must not lose them.
    std::deque<T> waiting;
    waiting.swap(waiting_);
    for (const T& s : waiting) consider(p, s);
    for (const auto& s : reader_.take()) {
      if (!s.info.valid_data) continue;  // instance disposed or unregistered: not a sample
      if constexpr (std::is_same_v<T, compass_msg_DeviceInfo>) p.names[s.data.device_id] = s.data.device_name;
      if (print_) consider(p, s.data);
    }
  }

 private:
  static constexpr size_t kMaxWaiting = 256;

  void consider(Printer& p, const T& s) {
    if (p.done()) return;
    const std::string id = s.device_id;
    const std::string& wanted = p.options().device;
    const auto it = p.names.find(id);
    if (device_matches(id, wanted, it == p.names.end() ? std::string() : it->second)) {
      p.print(name_, s);
    } else if (it == p.names.end() && waiting_.size() < kMaxWaiting) {
      waiting_.push_back(s);
    }
  }

  std::deque<T> waiting_;

  dds::Reader<T> reader_;
  std::string name_;
  bool print_;
};

std::unique_ptr<Subscription> subscribe(const bridge::BridgeDomain& d, const std::string& t, bool print) {
  const dds::Qos tel = qp::telemetry_reader(), state = qp::state_reader();
  if (t == "attitude") return std::make_unique<TopicSubscription<compass_msg_Attitude>>(d, d.attitude(), tel, t, print);
  if (t == "raw_imu") return std::make_unique<TopicSubscription<compass_msg_RawImu>>(d, d.raw_imu(), tel, t, print);
  if (t == "raw_mag") return std::make_unique<TopicSubscription<compass_msg_RawMag>>(d, d.raw_mag(), tel, t, print);
  if (t == "environment")
    return std::make_unique<TopicSubscription<compass_msg_Environment>>(d, d.environment(), tel, t, print);
  if (t == "device_info")
    return std::make_unique<TopicSubscription<compass_msg_DeviceInfo>>(d, d.device_info(), state, t, print);
  if (t == "device_status")
    return std::make_unique<TopicSubscription<compass_msg_DeviceStatus>>(d, d.device_status(), state, t, print);
  if (t == "calibration")
    return std::make_unique<TopicSubscription<compass_msg_Calibration>>(d, d.calibration(), state, t, print);
  return nullptr;
}

}  // namespace

int run_echo(const EchoOptions& o, std::FILE* out, const std::atomic<bool>& stop) {
  bridge::BridgeDomainSettings ds;
  ds.domain_id = o.domain;
  bridge::BridgeDomain domain(ds);
  Printer printer(o, out);

  std::vector<std::unique_ptr<Subscription>> subs;
  bool have_info = false;
  for (const auto& t : o.topics) {
    subs.push_back(subscribe(domain, t, true));
    have_info = have_info || t == "device_info";
  }
  // Device names come from DeviceInfo; subscribe to it quietly when filtering by device.
  if (!o.device.empty() && !have_info) subs.insert(subs.begin(), subscribe(domain, "device_info", false));

  dds::WaitSet waitset(domain.participant());
  for (size_t i = 0; i < subs.size(); ++i) waitset.attach_reader(subs[i]->handle(), static_cast<dds_attach_t>(i));

  using clock = std::chrono::steady_clock;
  const auto deadline = o.timeout_s ? clock::now() + std::chrono::duration_cast<clock::duration>(
                                                          std::chrono::duration<double>(*o.timeout_s))
                                    : clock::time_point::max();
  while (!stop.load() && !printer.done()) {
    const auto now = clock::now();
    if (now >= deadline) break;
    const auto slice = std::min<clock::duration>(deadline - now, std::chrono::milliseconds(100));
    waitset.wait(std::chrono::duration_cast<std::chrono::nanoseconds>(slice));
    for (auto& s : subs) s->drain(printer);  // DeviceInfo first, so names are known
  }

  if (printer.printed() == 0) return 1;
  if (o.count && printer.printed() < *o.count) return 2;
  return 0;
}

}  // namespace compass::echo
