// NMEA 0183 sentences for a heading sensor: HDG, HDT, ROT and XDR (pitch and roll), each framed
// as "$<talker><body>*<checksum>\r\n". Pure functions of plain numbers, so every byte is testable.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace compass::service::nmea {

// NMEA 0183 limit on one sentence, "$" to "\n" inclusive.
constexpr std::size_t kMaxSentenceChars = 82;

enum class Sentence { kHdg, kHdt, kXdr, kRot };

// "HDG" / "HDT" / "XDR" / "ROT".
const char* sentence_name(Sentence s);
// The inverse; nullopt for any other name.
std::optional<Sentence> sentence_from_name(std::string_view name);

// XOR of every character between '$' and '*' (the argument is exactly those), two upper-case hex digits.
std::string checksum_hex(std::string_view between_dollar_and_star);
// "$" + talker + body + "*" + checksum + "\r\n"; body starts with the sentence name ("HDG,...").
std::string frame(std::string_view talker, std::string_view body);

// Heading rounded to 0.1° and then wrapped to [0, 360): 359.96 → 0.0, -0.04 → 0.0, 360 → 0.0.
double round_heading_deg(double heading_deg);
// One decimal, no negative zero ("-0.0" → "0.0").
std::string one_decimal(double value);

// What one output instant knows. Headings in degrees clockwise from north, angles in degrees.
struct HeadingSample {
  double heading_magnetic_deg = 0.0;
  std::optional<double> declination_deg;       // east positive; known → HDG variation and HDT
  double pitch_deg = 0.0;                      // bow up positive
  double roll_deg = 0.0;                       // starboard down positive
  std::optional<double> rate_of_turn_deg_min;  // clockwise (to starboard) positive; unknown → no ROT
  bool trustworthy = true;                     // false: initialising, or heading without magnetometer for long
};

// $--HDG,<heading magnetic>,,,<variation>,<E|W>  (deviation empty: the compass is calibrated;
// variation empty when the declination is unknown).
std::string hdg(std::string_view talker, double heading_magnetic_deg, std::optional<double> variation_deg);
// $--HDT,<heading true>,T
std::string hdt(std::string_view talker, double heading_true_deg);
// $--ROT,<deg/min, negative to port>,<A|V>
std::string rot(std::string_view talker, double rate_deg_min, bool valid);
// $--XDR,A,<pitch>,D,PTCH,A,<roll>,D,ROLL
std::string xdr(std::string_view talker, double pitch_deg, double roll_deg);

// The sentences of `wanted` (in that order) for one sample. HDG, HDT and XDR have no status field,
// so an untrustworthy sample yields only ROT, marked V; HDT needs the declination, ROT a rate.
std::vector<std::string> sentences_for(std::string_view talker, const std::vector<Sentence>& wanted,
                                       const HeadingSample& sample);

// Heading change between two samples as a rate of turn, deg/min (shortest way round, so 359° → 1°
// is +2°); nullopt when the times are not increasing.
std::optional<double> rate_of_turn_deg_min(double heading0_deg, double t0_s, double heading1_deg, double t1_s);

}  // namespace compass::service::nmea
