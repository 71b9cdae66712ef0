// NMEA 0183 sentences against hand-computed ones (checksums worked out by XOR-ing the characters
// between '$' and '*' by hand, plus two published by other NMEA producers): layouts, rounding and
// wrapping, signs, the 82-character limit, and what an untrustworthy sample still sends.
#include <gtest/gtest.h>

#include <cmath>

#include "service/nmea_sentence.hpp"

using namespace compass::service::nmea;

TEST(NmeaSentence, ChecksumIsUpperCaseHexOfTheXor) {
  EXPECT_EQ(checksum_hex("HCHDT,127.9,T"), "24");
  EXPECT_EQ(checksum_hex("HCHDG,123.4,,,4.5,E"), "2C");
  EXPECT_EQ(checksum_hex(""), "00");
  EXPECT_EQ(checksum_hex("A"), "41");
  EXPECT_EQ(checksum_hex("Az"), "3B");  // 0x41 ^ 0x7A: upper-case letters in the digits
}

TEST(NmeaSentence, PublishedSentencesOfOtherProducers) {
  EXPECT_EQ(xdr("II", -0.3, -3.4), "$IIXDR,A,-0.3,D,PTCH,A,-3.4,D,ROLL*58\r\n");
  EXPECT_EQ(hdt("ML", 235.0), "$MLHDT,235.0,T*27\r\n");
}

TEST(NmeaSentence, Hdg) {
  EXPECT_EQ(hdg("HC", 123.4, 4.5), "$HCHDG,123.4,,,4.5,E*2C\r\n");
  EXPECT_EQ(hdg("HC", 359.97, -3.2), "$HCHDG,0.0,,,3.2,W*3A\r\n");     // west is negative
  EXPECT_EQ(hdg("HC", 45.0, std::nullopt), "$HCHDG,45.0,,,,*73\r\n");  // variation unknown: empty
  EXPECT_EQ(hdg("HE", 359.94, -0.01), "$HEHDG,359.9,,,0.0,E*29\r\n");
}

TEST(NmeaSentence, HdtRotXdr) {
  EXPECT_EQ(hdt("HC", 127.86), "$HCHDT,127.9,T*24\r\n");
  EXPECT_EQ(hdt("HC", 359.96), "$HCHDT,0.0,T*29\r\n");
  EXPECT_EQ(rot("HC", -12.34, true), "$HCROT,-12.3,A*30\r\n");
  EXPECT_EQ(rot("HC", 4.96, false), "$HCROT,5.0,V*3F\r\n");
  EXPECT_EQ(xdr("HC", -2.54, 10.06), "$HCXDR,A,-2.5,D,PTCH,A,10.1,D,ROLL*4D\r\n");
}

TEST(NmeaSentence, HeadingsWrapAfterRounding) {
  EXPECT_EQ(round_heading_deg(359.96), 0.0);
  EXPECT_EQ(round_heading_deg(359.94), 359.9);
  EXPECT_EQ(round_heading_deg(360.0), 0.0);
  EXPECT_EQ(round_heading_deg(-0.04), 0.0);
  EXPECT_FALSE(std::signbit(round_heading_deg(-0.04)));
  EXPECT_EQ(round_heading_deg(-0.06), 359.9);
  EXPECT_EQ(round_heading_deg(725.25), 5.3);
  EXPECT_EQ(round_heading_deg(0.05), 0.1);
  for (double h = -720.0; h < 720.0; h += 0.0137) {
    const double r = round_heading_deg(h);
    ASSERT_GE(r, 0.0) << h;
    ASSERT_LT(r, 360.0) << h;
    ASSERT_NE(one_decimal(r), "360.0") << h;
  }
}

TEST(NmeaSentence, NoNegativeZero) {
  EXPECT_EQ(one_decimal(-0.04), "0.0");
  EXPECT_EQ(one_decimal(-0.05), "-0.1");
  EXPECT_EQ(rot("HC", -0.01, true), "$HCROT,0.0,A*" + checksum_hex("HCROT,0.0,A") + "\r\n");
}

TEST(NmeaSentence, LongestSentencesFitIn82Characters) {
  const std::string longest[] = {hdg("HC", 359.9, -179.99), xdr("HC", -90.0, -179.99), rot("HC", -99999.9, false),
                                 hdt("HC", 359.9)};
  for (const auto& s : longest) {
    EXPECT_LE(s.size(), kMaxSentenceChars) << s;
    EXPECT_EQ(s.substr(s.size() - 2), "\r\n");
  }
}

TEST(NmeaSentence, SampleToSentences) {
  HeadingSample s;
  s.heading_magnetic_deg = 100.0;
  s.declination_deg = 3.5;
  s.pitch_deg = 1.0;
  s.roll_deg = -2.0;
  s.rate_of_turn_deg_min = 6.0;
  const std::vector<Sentence> all = {Sentence::kHdg, Sentence::kHdt, Sentence::kXdr, Sentence::kRot};
  auto out = sentences_for("HC", all, s);
  ASSERT_EQ(out.size(), 4u);
  EXPECT_EQ(out[0], hdg("HC", 100.0, 3.5));
  EXPECT_EQ(out[1], hdt("HC", 103.5));  // true = magnetic + east declination
  EXPECT_EQ(out[2], xdr("HC", 1.0, -2.0));
  EXPECT_EQ(out[3], rot("HC", 6.0, true));

  // True heading wraps too: 358 + 3.5 → 1.5.
  s.heading_magnetic_deg = 358.0;
  EXPECT_EQ(sentences_for("HC", {Sentence::kHdt}, s).at(0), "$HCHDT,1.5,T*" + checksum_hex("HCHDT,1.5,T") + "\r\n");

  // Declination unknown: HDG without variation, no HDT.
  s.declination_deg.reset();
  out = sentences_for("HC", all, s);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0], hdg("HC", 358.0, std::nullopt));
  EXPECT_EQ(out[1].substr(3, 3), "XDR");

  // Untrustworthy: only the sentence with a status field goes, marked invalid.
  s.trustworthy = false;
  out = sentences_for("HC", all, s);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0], rot("HC", 6.0, false));

  // Order follows the configuration; no rate yet: no ROT.
  s.trustworthy = true;
  s.rate_of_turn_deg_min.reset();
  out = sentences_for("GP", {Sentence::kRot, Sentence::kXdr, Sentence::kHdg}, s);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].substr(0, 6), "$GPXDR");
  EXPECT_EQ(out[1].substr(0, 6), "$GPHDG");
}

TEST(NmeaSentence, RateOfTurnSignAndWrap) {
  EXPECT_DOUBLE_EQ(*rate_of_turn_deg_min(10.0, 0.0, 11.0, 1.0), 60.0);    // to starboard: positive
  EXPECT_DOUBLE_EQ(*rate_of_turn_deg_min(10.0, 0.0, 9.5, 0.5), -60.0);    // to port: negative
  EXPECT_NEAR(*rate_of_turn_deg_min(359.0, 2.0, 1.0, 3.0), 120.0, 1e-9);  // across north the short way
  EXPECT_NEAR(*rate_of_turn_deg_min(1.0, 2.0, 359.0, 3.0), -120.0, 1e-9);
  EXPECT_FALSE(rate_of_turn_deg_min(1.0, 2.0, 2.0, 2.0));
  EXPECT_FALSE(rate_of_turn_deg_min(1.0, 3.0, 2.0, 2.0));
}

TEST(NmeaSentence, Names) {
  EXPECT_EQ(sentence_from_name("XDR"), Sentence::kXdr);
  EXPECT_FALSE(sentence_from_name("xdr"));
  EXPECT_FALSE(sentence_from_name("GGA"));
  EXPECT_STREQ(sentence_name(Sentence::kHdg), "HDG");
}
