// NMEA 0183 sentence formatting: fields, rounding, checksums.
#include "service/nmea_sentence.hpp"

#include <cmath>
#include <cstdio>

namespace compass::service::nmea {

const char* sentence_name(Sentence s) {
  switch (s) {
    case Sentence::kHdg: return "HDG";
    case Sentence::kHdt: return "HDT";
    case Sentence::kXdr: return "XDR";
    case Sentence::kRot: return "ROT";
  }
  return "?";
}

std::optional<Sentence> sentence_from_name(std::string_view name) {
  for (Sentence s : {Sentence::kHdg, Sentence::kHdt, Sentence::kXdr, Sentence::kRot}) {
    if (name == sentence_name(s)) return s;
  }
  return std::nullopt;
}

std::string checksum_hex(std::string_view between_dollar_and_star) {
  unsigned char sum = 0;
  for (char c : between_dollar_and_star) sum ^= static_cast<unsigned char>(c);
  static constexpr char kHex[] = "0123456789ABCDEF";
  return {kHex[sum >> 4], kHex[sum & 0x0f]};
}

std::string frame(std::string_view talker, std::string_view body) {
  std::string inner;
  inner.reserve(talker.size() + body.size());
  inner.append(talker).append(body);
  return "$" + inner + "*" + checksum_hex(inner) + "\r\n";
}

double round_heading_deg(double heading_deg) {
  // Rounding first, wrapping second: wrapping first would let 359.96 round up to 360.0.
  double r = std::round(heading_deg * 10.0) / 10.0;
  r = std::fmod(r, 360.0);
  if (r < 0.0) r += 360.0;
  // fmod keeps the 0.1 grid only approximately; snap back onto it (and 360 - tiny onto 0).
  r = std::round(r * 10.0) / 10.0;
  if (r >= 360.0) r = 0.0;
  return r + 0.0;  // no negative zero
}

std::string one_decimal(double value) {
  double r = std::round(value * 10.0) / 10.0 + 0.0;
  if (r == 0.0) r = 0.0;  // -0.0 compares equal to 0.0: this drops its sign
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", r);
  return buf;
}

std::string hdg(std::string_view talker, double heading_magnetic_deg, std::optional<double> variation_deg) {
  std::string body = "HDG," + one_decimal(round_heading_deg(heading_magnetic_deg)) + ",,,";
  if (variation_deg && std::isfinite(*variation_deg)) {
    const std::string magnitude = one_decimal(std::fabs(*variation_deg));
    // A variation that rounds to 0.0 has no direction worth arguing about: E.
    body += magnitude + "," + (*variation_deg < 0.0 && magnitude != "0.0" ? "W" : "E");
  } else {
    body += ",";
  }
  return frame(talker, body);
}

std::string hdt(std::string_view talker, double heading_true_deg) {
  return frame(talker, "HDT," + one_decimal(round_heading_deg(heading_true_deg)) + ",T");
}

std::string rot(std::string_view talker, double rate_deg_min, bool valid) {
  return frame(talker, "ROT," + one_decimal(rate_deg_min) + "," + (valid ? "A" : "V"));
}

std::string xdr(std::string_view talker, double pitch_deg, double roll_deg) {
  return frame(talker, "XDR,A," + one_decimal(pitch_deg) + ",D,PTCH,A," + one_decimal(roll_deg) + ",D,ROLL");
}

std::vector<std::string> sentences_for(std::string_view talker, const std::vector<Sentence>& wanted,
                                       const HeadingSample& sample) {
  std::vector<std::string> out;
  const bool dec_known = sample.declination_deg && std::isfinite(*sample.declination_deg);
  for (Sentence s : wanted) {
    switch (s) {
      case Sentence::kHdg:
        if (sample.trustworthy) out.push_back(hdg(talker, sample.heading_magnetic_deg, sample.declination_deg));
        break;
      case Sentence::kHdt:
        if (sample.trustworthy && dec_known) {
          out.push_back(hdt(talker, sample.heading_magnetic_deg + *sample.declination_deg));
        }
        break;
      case Sentence::kXdr:
        if (sample.trustworthy) out.push_back(xdr(talker, sample.pitch_deg, sample.roll_deg));
        break;
      case Sentence::kRot:
        if (sample.rate_of_turn_deg_min && std::isfinite(*sample.rate_of_turn_deg_min)) {
          out.push_back(rot(talker, *sample.rate_of_turn_deg_min, sample.trustworthy));
        }
        break;
    }
  }
  return out;
}

std::optional<double> rate_of_turn_deg_min(double heading0_deg, double t0_s, double heading1_deg, double t1_s) {
  if (!(t1_s > t0_s)) return std::nullopt;
  double d = std::fmod(heading1_deg - heading0_deg, 360.0);
  if (d > 180.0) d -= 360.0;
  if (d < -180.0) d += 360.0;
  return d / (t1_s - t0_s) * 60.0;
}

}  // namespace compass::service::nmea
