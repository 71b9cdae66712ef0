// Parameter storage: serialisation round trip, the flash A/B record logic over a simulated flash
// (page switching, power loss at every point of a write and during an erase, corruption), and the
// Device falling back to defaults on blank or corrupt storage.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "core/device/flash_ab_storage.hpp"
#include "core/device/params.hpp"
#include "core/device/sim_flash.hpp"
#include "../protocol/sample_messages.hpp"

using namespace compass::core::device;

namespace {

Params sample_params(std::uint32_t n) {
  Params p = default_params(Preset::kMoving);
  p.rates.imu_rate_chz = static_cast<std::uint16_t>(1000 + n);
  p.estimator = compass::core::EstimatorId::kThesis;
  p.calibration.calibration_id = 77 + n;
  p.calibration.hard_iron_ut[0] = 12.5f + static_cast<float>(n);
  p.calibration.soft_iron[4] = 1.02f;
  p.calibration.fit_residual_ut = NAN;
  p.boot_count = n;
  return p;
}

std::vector<std::uint8_t> record_of(const Params& p) {
  std::vector<std::uint8_t> r(kParamsRecordSize);
  serialize_params(p, r.data());
  return r;
}

// What a boot would load: the newest record, parsed.
bool boot_load(Flash& flash, Params& out) {
  FlashAbStorage storage(flash);
  std::uint8_t buf[256];
  std::size_t size = 0;
  return storage.load(buf, sizeof buf, size) == LoadResult::kOk && deserialize_params(buf, size, out);
}

}  // namespace

TEST(Params, RoundTripKeepsEveryField) {
  const Params p = sample_params(3);
  const auto r = record_of(p);
  Params q;
  ASSERT_TRUE(deserialize_params(r.data(), r.size(), q));
  EXPECT_EQ(record_of(q), r);
  EXPECT_EQ(q.rates.imu_rate_chz, 1003);
  EXPECT_EQ(q.estimator, compass::core::EstimatorId::kThesis);
  EXPECT_FLOAT_EQ(q.calibration.hard_iron_ut[0], 15.5f);
  EXPECT_TRUE(std::isnan(q.calibration.fit_residual_ut));
  EXPECT_EQ(q.boot_count, 3u);
}

TEST(Params, RejectsWrongLayoutSizeAndOutOfRangeFields) {
  auto r = record_of(sample_params(1));
  Params q;
  EXPECT_FALSE(deserialize_params(r.data(), r.size() - 1, q));
  r[0] = kParamsLayoutVersion + 1;
  EXPECT_FALSE(deserialize_params(r.data(), r.size(), q));
  Params bad = sample_params(1);
  bad.imu.gyro_range_code = 9;
  EXPECT_FALSE(params_valid(bad));
  bad = sample_params(1);
  bad.calibration.mag_to_imu_wxyz[0] = 2.f;  // not a unit quaternion
  EXPECT_FALSE(params_valid(bad));
  bad = sample_params(1);
  bad.calibration.hard_iron_ut[1] = INFINITY;
  EXPECT_FALSE(params_valid(bad));
  EXPECT_TRUE(params_valid(default_params(Preset::kThesis)));
  EXPECT_EQ(default_params(Preset::kThesis).i2c_hz, 50000u);
}

namespace {
// Every protocol 1.1 calibration field off its default, within the validation limits.
// The protocol tests' 1.1 calibration (non-trivial misalignment, gyro matrix, tempcos), stored.
Params params_with_full_model() {
  Params p = sample_params(5);
  p.calibration = compass::protocol::testing::sample_calibration(false);
  p.calibration.reference_temperature_c = 31.25f;
  return p;
}
}  // namespace

TEST(Params, RoundTripKeepsTheProtocol11CalibrationFields) {
  const Params p = params_with_full_model();
  ASSERT_TRUE(params_valid(p));
  const auto r = record_of(p);
  ASSERT_EQ(r.size(), 245u);
  EXPECT_EQ(r[0], 2);  // layout 2
  Params q;
  ASSERT_TRUE(deserialize_params(r.data(), r.size(), q));
  for (int i = 0; i < 9; ++i) {
    EXPECT_EQ(q.calibration.acc_misalignment[i], p.calibration.acc_misalignment[i]) << i;
    EXPECT_EQ(q.calibration.gyro_matrix[i], p.calibration.gyro_matrix[i]) << i;
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(q.calibration.acc_bias_tempco_m_s2_per_c[i], p.calibration.acc_bias_tempco_m_s2_per_c[i]);
    EXPECT_EQ(q.calibration.gyro_bias_tempco_rad_s_per_c[i], p.calibration.gyro_bias_tempco_rad_s_per_c[i]);
  }
  EXPECT_EQ(q.calibration.reference_temperature_c, 31.25f);
  EXPECT_EQ(record_of(q), r);
}

// A record that firmware of protocol 1.0 stored (layout 1: 145 bytes, ending with boot_count) loads,
// with the 1.1 fields at their defaults, so a firmware update keeps the unit's calibration.
TEST(Params, Layout1RecordOfOlderFirmwareStillLoads) {
  const Params p = params_with_full_model();
  auto r = record_of(p);
  // Layout 1 is layout 2's first 145 bytes with version byte 1; the boundary is where layout 1 had
  // boot_count (u32 LE at offset 141).
  r.resize(kParamsRecordSizeV1);
  r[0] = 1;
  ASSERT_EQ(kParamsRecordSizeV1, 145u);
  EXPECT_EQ(r[141] | r[142] << 8 | r[143] << 16 | static_cast<std::uint32_t>(r[144]) << 24, p.boot_count);
  Params q;
  ASSERT_TRUE(deserialize_params(r.data(), r.size(), q));
  EXPECT_EQ(q.calibration.calibration_id, p.calibration.calibration_id);
  EXPECT_FLOAT_EQ(q.calibration.hard_iron_ut[0], p.calibration.hard_iron_ut[0]);
  EXPECT_EQ(q.boot_count, p.boot_count);
  for (int i = 0; i < 9; ++i) {
    EXPECT_EQ(q.calibration.acc_misalignment[i], i % 4 == 0 ? 1.f : 0.f) << i;
    EXPECT_EQ(q.calibration.gyro_matrix[i], i % 4 == 0 ? 1.f : 0.f) << i;
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(q.calibration.acc_bias_tempco_m_s2_per_c[i], 0.f);
    EXPECT_EQ(q.calibration.gyro_bias_tempco_rad_s_per_c[i], 0.f);
  }
  EXPECT_EQ(q.calibration.reference_temperature_c, 25.f);
  // Layout 1 with layout 2's size (or the reverse) is neither.
  auto mixed = record_of(p);
  mixed[0] = 1;
  EXPECT_FALSE(deserialize_params(mixed.data(), mixed.size(), q));
  r[0] = 2;
  EXPECT_FALSE(deserialize_params(r.data(), r.size(), q));
}

TEST(Params, Protocol11FieldsAreValidated) {
  ASSERT_TRUE(params_valid(params_with_full_model()));
  using Model = compass::protocol::CalibrationModel;
  auto bad = [](void (*change)(Model&)) {
    Params p = params_with_full_model();
    change(p.calibration);
    return !params_valid(p);
  };
  EXPECT_TRUE(bad([](Model& c) { c.acc_misalignment[1] = 0.15f; }));  // beyond 0.1 of identity
  EXPECT_TRUE(bad([](Model& c) { c.acc_misalignment[0] = -1.f; }));   // a mirrored axis
  EXPECT_TRUE(bad([](Model& c) { c.gyro_matrix[8] = 1.25f; }));       // beyond 0.2
  EXPECT_TRUE(bad([](Model& c) { c.gyro_matrix[3] = NAN; }));
  EXPECT_TRUE(bad([](Model& c) { c.acc_bias_tempco_m_s2_per_c[2] = 0.06f; }));
  EXPECT_TRUE(bad([](Model& c) { c.gyro_bias_tempco_rad_s_per_c[0] = -0.02f; }));
  EXPECT_TRUE(bad([](Model& c) { c.gyro_bias_tempco_rad_s_per_c[1] = INFINITY; }));
  EXPECT_TRUE(bad([](Model& c) { c.reference_temperature_c = 130.f; }));
  EXPECT_TRUE(bad([](Model& c) { c.reference_temperature_c = NAN; }));
  EXPECT_FALSE(bad([](Model& c) { c.gyro_matrix[4] = 1.15f; }));  // 15 % gyro scale: allowed
  // A record carrying an invalid 1.1 field is refused as a whole.
  Params p = params_with_full_model();
  p.calibration.gyro_matrix[0] = 2.f;
  const auto r = record_of(p);
  Params q;
  EXPECT_FALSE(deserialize_params(r.data(), r.size(), q));
}

TEST(FlashAbStorage, BlankFlashLoadsNothing) {
  SimFlash flash;
  FlashAbStorage storage(flash);
  std::uint8_t buf[256];
  std::size_t size = 0;
  EXPECT_EQ(storage.load(buf, sizeof buf, size), LoadResult::kEmpty);
}

TEST(FlashAbStorage, NewestRecordWinsAcrossPageSwitches) {
  SimFlash flash;
  FlashAbStorage storage(flash);
  // 145-byte records take 160 bytes: 6 per 1 KB page, so 40 saves switch pages several times.
  for (std::uint32_t n = 1; n <= 40; ++n) {
    const auto r = record_of(sample_params(n));
    ASSERT_TRUE(storage.store(r.data(), r.size())) << n;
    Params q;
    ASSERT_TRUE(boot_load(flash, q)) << n;
    EXPECT_EQ(q.boot_count, n);
  }
  EXPECT_GE(flash.erase_count(), 6u);
  EXPECT_EQ(storage.newest_sequence(), 40u);
}

TEST(FlashAbStorage, PowerLossAtEveryHalfWordOfAWriteKeepsTheOldOrTheNewRecord) {
  // For the append case and the page-switch case, cut power after k half-words for every k.
  for (std::uint32_t before : {3u, 6u}) {  // 6 records fill page A: the next write erases page B
    const std::size_t half_words = flash_record_size(kParamsRecordSize) / 2;
    for (std::uint32_t k = 0; k <= half_words; ++k) {
      SimFlash flash;
      FlashAbStorage storage(flash);
      for (std::uint32_t n = 1; n <= before; ++n) {
        const auto r = record_of(sample_params(n));
        ASSERT_TRUE(storage.store(r.data(), r.size()));
      }
      flash.lose_power_after_half_words(k);
      const auto next = record_of(sample_params(before + 1));
      const bool stored = storage.store(next.data(), next.size());
      flash.power_on();
      Params q;
      ASSERT_TRUE(boot_load(flash, q)) << "before " << before << " k " << k;
      if (stored) {
        EXPECT_EQ(q.boot_count, before + 1);
      } else {
        EXPECT_EQ(q.boot_count, before) << "k " << k;  // torn record ignored, old one in force
      }
      // And the storage keeps working after the loss.
      const auto later = record_of(sample_params(100 + k));
      ASSERT_TRUE(storage.store(later.data(), later.size())) << "k " << k;
      ASSERT_TRUE(boot_load(flash, q));
      EXPECT_EQ(q.boot_count, 100 + k);
    }
  }
}

TEST(FlashAbStorage, PowerLossDuringTheEraseKeepsTheOldRecord) {
  SimFlash flash;
  FlashAbStorage storage(flash);
  for (std::uint32_t n = 1; n <= 6; ++n) {
    const auto r = record_of(sample_params(n));
    ASSERT_TRUE(storage.store(r.data(), r.size()));
  }
  // Fill page B with old records first so the half-erased page holds half-old data.
  for (std::uint32_t n = 7; n <= 12; ++n) {
    const auto r = record_of(sample_params(n));
    ASSERT_TRUE(storage.store(r.data(), r.size()));
  }
  flash.lose_power_during_next_erase();  // the 13th save erases page A
  const auto r = record_of(sample_params(13));
  EXPECT_FALSE(storage.store(r.data(), r.size()));
  flash.power_on();
  Params q;
  ASSERT_TRUE(boot_load(flash, q));
  EXPECT_EQ(q.boot_count, 12u);
  ASSERT_TRUE(storage.store(r.data(), r.size()));
  ASSERT_TRUE(boot_load(flash, q));
  EXPECT_EQ(q.boot_count, 13u);
}

TEST(FlashAbStorage, CorruptNewestRecordFallsBackToThePreviousOne) {
  SimFlash flash;
  FlashAbStorage storage(flash);
  for (std::uint32_t n = 1; n <= 2; ++n) {
    const auto r = record_of(sample_params(n));
    ASSERT_TRUE(storage.store(r.data(), r.size()));
  }
  const std::size_t second = flash_record_size(kParamsRecordSize);
  flash.raw()[second + 20] ^= 0x10;  // one bit of the newest payload
  Params q;
  ASSERT_TRUE(boot_load(flash, q));
  EXPECT_EQ(q.boot_count, 1u);
}

TEST(FlashAbStorage, GarbageEverywhereIsCorruptNotARecord) {
  SimFlash flash;
  for (std::size_t i = 0; i < 2 * SimFlash::kPageSize; ++i) flash.raw()[i] = static_cast<std::uint8_t>(i * 37 + 11);
  FlashAbStorage storage(flash);
  std::uint8_t buf[256];
  std::size_t size = 0;
  EXPECT_EQ(storage.load(buf, sizeof buf, size), LoadResult::kCorrupt);
  // A save onto a garbage page erases it first (it has no room), then works.
  const auto r = record_of(sample_params(5));
  ASSERT_TRUE(storage.store(r.data(), r.size()));
  Params q;
  ASSERT_TRUE(boot_load(flash, q));
  EXPECT_EQ(q.boot_count, 5u);
}

TEST(FlashAbStorage, ValidRecordOfAnotherLayoutIsNotMisread) {
  SimFlash flash;
  FlashAbStorage storage(flash);
  auto r = record_of(sample_params(4));
  r[0] = 99;  // a future layout version: CRC fine, content not ours
  ASSERT_TRUE(storage.store(r.data(), r.size()));
  Params q;
  EXPECT_FALSE(boot_load(flash, q));
}

TEST(FlashAbStorage, EraseAndProgramTimeIsChargedToTheClock) {
  struct CountingClock final : compass::core::bus::Clock {
    std::uint64_t t{0};
    std::uint64_t now_us() override { return t; }
    void delay_us(std::uint32_t us) override { t += us; }
  } clock;
  SimFlash flash(&clock);
  FlashAbStorage storage(flash);
  const auto r = record_of(sample_params(1));
  // Layout 2: 245 bytes -> 260 on flash = 130 half-words; three records fill a 1 KB page.
  const std::size_t half_words = flash_record_size(kParamsRecordSize) / 2;
  const std::size_t per_page = flash.page_size() / flash_record_size(kParamsRecordSize);
  ASSERT_EQ(half_words, 130u);
  ASSERT_EQ(per_page, 3u);
  ASSERT_TRUE(storage.store(r.data(), r.size()));  // blank page: no erase
  EXPECT_EQ(clock.t, half_words * SimFlash::kProgramTimeUsPerHalfWord);
  for (std::size_t i = 0; i < per_page; ++i) ASSERT_TRUE(storage.store(r.data(), r.size()));  // the last erases
  EXPECT_EQ(clock.t, (per_page + 1) * half_words * SimFlash::kProgramTimeUsPerHalfWord + SimFlash::kEraseTimeUs);
}

TEST(RamParamStorage, RoundTrip) {
  RamParamStorage ram;
  std::uint8_t buf[256];
  std::size_t size = 0;
  EXPECT_EQ(ram.load(buf, sizeof buf, size), LoadResult::kEmpty);
  const auto r = record_of(sample_params(9));
  ASSERT_TRUE(ram.store(r.data(), r.size()));
  ASSERT_EQ(ram.load(buf, sizeof buf, size), LoadResult::kOk);
  EXPECT_EQ(std::vector<std::uint8_t>(buf, buf + size), r);
}
