// The NMEA output's sampling, trust and schedule.
#include "service/nmea_output.hpp"

#include <spdlog/spdlog.h>

#include <boost/asio/steady_timer.hpp>
#include <cmath>
#include <functional>

namespace compass::service {

namespace asio = boost::asio;

void NmeaSampler::on_attitude(const compass_msg_Attitude& a, Clock::time_point now) {
  Held& h = a.source == compass_msg_HOST ? host_ : device_;
  h.attitude = a;
  h.received = now;
  h.present = true;
  if ((a.flags & compass_msg_ATTITUDE_MAG_UNAVAILABLE) == 0) {
    h.mag_unavailable_since.reset();
  } else if (!h.mag_unavailable_since) {
    h.mag_unavailable_since = now;
  }
}

std::optional<nmea::HeadingSample> NmeaSampler::sample(Clock::time_point now) {
  const auto fresh = [&](const Held& h) { return h.present && now - h.received <= kNmeaFreshness; };
  const Held* h = fresh(host_) ? &host_ : fresh(device_) ? &device_ : nullptr;
  if (h == nullptr) return std::nullopt;
  const compass_msg_Source source = h == &host_ ? compass_msg_HOST : compass_msg_DEVICE;
  if (source != source_) history_.clear();  // the two estimators' headings are not one series
  source_ = source;
  const compass_msg_Attitude& a = h->attitude;

  nmea::HeadingSample s;
  s.heading_magnetic_deg = a.heading_magnetic_deg;
  if ((a.flags & compass_msg_ATTITUDE_TRUE_HEADING) != 0 && std::isfinite(a.declination_deg)) {
    s.declination_deg = a.declination_deg;
  }
  s.pitch_deg = a.pitch_deg;
  s.roll_deg = a.roll_deg;
  const bool initialising = (a.flags & compass_msg_ATTITUDE_INITIALISING) != 0;
  const bool mag_gone_long = h->mag_unavailable_since && now - *h->mag_unavailable_since > kNmeaMagUnavailableTrusted;
  const bool finite = std::isfinite(a.heading_magnetic_deg) && std::isfinite(a.pitch_deg) && std::isfinite(a.roll_deg);
  s.trustworthy = !initialising && !mag_gone_long && finite;

  // Device time, not host time: the heading change belongs to the sensor's clock.
  const double t_s = static_cast<double>(a.device_time_us) * 1e-6;
  if (!history_.empty() && t_s < history_.back().t_s) history_.clear();  // the device restarted
  if (history_.empty() || t_s > history_.back().t_s) history_.push_back({t_s, a.heading_magnetic_deg});
  while (history_.size() > 2 && t_s - history_[1].t_s >= kNmeaRotWindowS) history_.erase(history_.begin());
  if (history_.size() >= 2 && finite) {
    s.rate_of_turn_deg_min =
        nmea::rate_of_turn_deg_min(history_.front().heading_deg, history_.front().t_s, a.heading_magnetic_deg, t_s);
  }
  return s;
}

struct NmeaOutput::Impl : std::enable_shared_from_this<Impl> {
  Impl(asio::io_context& io, std::string name, NmeaConfig cfg)
      : timer(io), device(std::move(name)), config(std::move(cfg)) {
    for (const auto& n : config.sentences) {
      if (auto s = nmea::sentence_from_name(n)) wanted.push_back(*s);
    }
    period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(1.0 / config.rate_hz));
  }

  void open(asio::io_context& io) {
    const auto attempt = [&](const char* key, const std::function<std::shared_ptr<NmeaSink>()>& make) {
      try {
        sinks.push_back(make());
      } catch (const std::exception& e) {
        spdlog::error("{}: nmea.{}: {}; this output stays off", device, key, e.what());
      }
    };
    if (!config.udp.empty()) attempt("udp", [&] { return make_udp_sink(io, config.udp); });
    if (config.tcp) attempt("tcp", [&] { return make_tcp_sink(io, *config.tcp, device); });
    if (!config.pty.empty()) attempt("pty", [&] { return make_pty_sink(io, config.pty); });
  }

  void arm() {
    next += period;
    const auto now = std::chrono::steady_clock::now();
    if (next < now) next = now;  // the loop was held up: no burst to catch up
    timer.expires_at(next);
    timer.async_wait([self = shared_from_this()](const boost::system::error_code& ec) {
      if (ec || self->stopped) return;
      self->tick();
      self->arm();
    });
  }

  void tick() {
    const auto s = sampler.sample(std::chrono::steady_clock::now());
    if (!s) {
      ++counters.no_attitude;
      return;
    }
    ++counters.sets;
    if (!s->trustworthy) ++counters.untrustworthy;
    const auto sentences = nmea::sentences_for(config.talker, wanted, *s);
    for (auto& sink : sinks) sink->send(sentences);
  }

  void stop() {
    stopped = true;
    timer.cancel();
    for (auto& sink : sinks) sink->stop();
  }

  asio::steady_timer timer;
  std::string device;
  NmeaConfig config;
  std::vector<nmea::Sentence> wanted;
  std::chrono::steady_clock::duration period{};
  std::chrono::steady_clock::time_point next{};
  std::vector<std::shared_ptr<NmeaSink>> sinks;
  NmeaSampler sampler;
  NmeaOutputCounters counters;
  bool stopped = false;
};

NmeaOutput::NmeaOutput(asio::io_context& io, const std::string& device_name, const NmeaConfig& config)
    : impl_(std::make_shared<Impl>(io, device_name, config)) {
  impl_->open(io);
  impl_->next = std::chrono::steady_clock::now();
  impl_->arm();
}

NmeaOutput::~NmeaOutput() { impl_->stop(); }

void NmeaOutput::on_attitude(const compass_msg_Attitude& a) {
  impl_->sampler.on_attitude(a, std::chrono::steady_clock::now());
}

NmeaOutputCounters NmeaOutput::counters() const {
  NmeaOutputCounters c = impl_->counters;
  for (const auto& sink : impl_->sinks) {
    const auto s = sink->counters();
    c.sinks.sentences += s.sentences;
    c.sinks.udp_datagrams += s.udp_datagrams;
    c.sinks.udp_errors += s.udp_errors;
    c.sinks.tcp_accepted += s.tcp_accepted;
    c.sinks.tcp_refused += s.tcp_refused;
    c.sinks.tcp_dropped += s.tcp_dropped;
    c.sinks.pty_dropped += s.pty_dropped;
  }
  return c;
}

}  // namespace compass::service
