// compass-top without a terminal or DDS: frames drawn from made-up devices (width, literal
// device_id and link state, colour or none, sort, filter, detail pane), the keys, the snapshots
// and the rate meters.
#include "columns.hpp"
#include "fleet_model.hpp"
#include "snapshot_output.hpp"
#include "table_view.hpp"
#include "terminal.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstring>
#include <sstream>

namespace compass::top {
namespace {

using namespace std::chrono_literals;

template <size_t N>
void set(char (&dst)[N], const std::string& s) {
  std::memset(dst, 0, N);
  std::memcpy(dst, s.data(), std::min(N - 1, s.size()));
}

// Two devices through the model, as the DDS side would feed them.
std::vector<DeviceView> fleet(FleetModel& m, Clock::time_point t0, const std::string& long_id = "") {
  auto lock = m.lock();
  const std::vector<std::string> ids = {"hostb/sim1", "hosta/sim0", long_id};
  double heading = 10;
  for (const auto& id : ids) {
    if (id.empty()) continue;
    compass_msg_DeviceStatus st{};
    set(st.device_id, id);
    st.link_state = id == "hostb/sim1" ? compass_msg_DISCONNECTED : compass_msg_STREAMING;
    st.calibration_state = compass_msg_LOADED;
    st.in_run_calibration = id == "hostb/sim1" ? compass_msg_IN_RUN_REJECTED : compass_msg_IN_RUN_CONVERGED;
    st.divergence_deg = 0.5;
    st.link_load = 0.52;
    m.on_status_locked(st, t0);
    compass_msg_DeviceInfo info{};
    set(info.device_id, id);
    set(info.device_name, id.substr(id.find('/') + 1));
    set(info.firmware_version, "1.1.0+beef");
    info.imu_rate_hz = 224.2;
    info.attitude_rate_hz = 100;
    m.on_info_locked(info, t0);
    compass_msg_Attitude a{};
    set(a.device_id, id);
    a.source = compass_msg_HOST;
    a.heading_magnetic_deg = heading;
    a.heading_true_deg = heading + 3;
    a.flags = compass_msg_ATTITUDE_TRUE_HEADING;
    a.roll_deg = -1.5;
    a.pitch_deg = 2.25;
    a.heading_accuracy_deg = 1.25;
    heading += 100;
    m.on_attitude_locked(a, t0);
    compass_msg_RawImu imu{};
    set(imu.device_id, id);
    imu.accel_m_s2[2] = 9.806;
    m.on_imu_locked(imu, t0);
    m.on_imu_locked(imu, t0 + 2s);  // still streaming when the snapshot is taken
    st.crc_errors = 4;
    m.on_status_locked(st, t0 + 2s);  // 4 CRC errors in 2 s
  }
  lock.unlock();
  return m.snapshot(t0 + 2s);
}

TEST(TopView, FrameFitsEightyByTwentyFourAndKeepsIdsLiteral) {
  FleetModel m;
  const auto rows = visible_rows(ViewState{}, fleet(m, Clock::now()));
  FrameStyle style{false, "compass-top test"};
  const auto lines = render(ViewState{}, rows, 80, 24, style);
  ASSERT_EQ(lines.size(), 24u);
  for (const auto& l : lines) EXPECT_LE(visible_width(l), 80) << l;
  std::string all;
  for (const auto& l : lines) all += l + "\n";
  EXPECT_NE(all.find("hosta/sim0 STREAMING"), std::string::npos) << all;
  EXPECT_NE(all.find("hostb/sim1 DISCONNECTED"), std::string::npos) << all;
  EXPECT_NE(all.find("DEVICE"), std::string::npos);
  EXPECT_NE(all.find(" 13.0 "), std::string::npos) << "true heading of sim0\n" << all;
  EXPECT_NE(all.find(" HOST "), std::string::npos) << all;
  EXPECT_EQ(all.find("TEMP"), std::string::npos) << "TEMP lies beyond 80 columns\n" << all;
  // No colour: only reverse video (header, selection), no foreground colours.
  EXPECT_EQ(all.find("\x1b[3"), std::string::npos) << all;
  EXPECT_EQ(all.find("\x1b[1;3"), std::string::npos) << all;
}

TEST(TopView, WideFrameShowsEveryColumn) {
  FleetModel m;
  const auto rows = visible_rows(ViewState{}, fleet(m, Clock::now()));
  const auto lines = render(ViewState{}, rows, 200, 30, FrameStyle{true, "t"});
  std::string all;
  for (const auto& l : lines) all += l + "\n";
  for (const auto& c : screen_columns()) EXPECT_NE(all.find(c.header), std::string::npos) << c.header;
  EXPECT_NE(all.find("32mSTREAMING"), std::string::npos) << "STREAMING in green (reverse on the selected row)";
  EXPECT_NE(all.find("\x1b[1;31mDISCONNECTED"), std::string::npos) << "DISCONNECTED in red";
  EXPECT_NE(all.find("32mCONVERGED"), std::string::npos) << "a converged in-run estimate in green";
  EXPECT_NE(all.find("33mREJECTED"), std::string::npos) << "a rejected in-run estimate in yellow";
  EXPECT_NE(all.find("2.0"), std::string::npos) << "CRC/s from the counters";
  EXPECT_NE(all.find("52%"), std::string::npos) << "link load";
}

TEST(TopView, LongIdsAndNarrowTerminalsCutTheLineNotTheId) {
  FleetModel m;
  const std::string long_id = "a-very-long-hostname.example.org/mast-compass-forward";
  const auto rows = visible_rows(ViewState{}, fleet(m, Clock::now(), long_id));
  for (int width : {40, 80}) {
    const auto lines = render(ViewState{}, rows, width, 24, FrameStyle{false, "t"});
    std::string all;
    for (const auto& l : lines) {
      EXPECT_LE(visible_width(l), width) << l;
      all += l + "\n";
    }
    EXPECT_NE(all.find("hosta/sim0"), std::string::npos) << all;
    if (width == 80) {
      EXPECT_NE(all.find(long_id + " STREAMING"), std::string::npos) << all;
    } else {
      EXPECT_NE(all.find(long_id.substr(0, 38)), std::string::npos) << all;
    }
  }
}

TEST(TopView, SortFilterSelectAndDetail) {
  FleetModel m;
  const auto all = fleet(m, Clock::now());
  ViewState st;
  auto rows = visible_rows(st, all);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].device_id, "hosta/sim0");  // by DEVICE ascending
  ASSERT_TRUE(apply_key(st, Key::kChar, 'r', rows));
  rows = visible_rows(st, all);
  EXPECT_EQ(rows[0].device_id, "hostb/sim1");
  // '>' twice: LINK, then HDG (sim1 has 10, sim0 110), still descending.
  apply_key(st, Key::kChar, '>', rows);
  apply_key(st, Key::kChar, '>', rows);
  EXPECT_STREQ(screen_columns()[st.sort_column].header, "HDG");
  rows = visible_rows(st, all);
  EXPECT_EQ(rows[0].device_id, "hosta/sim0");
  EXPECT_EQ(rows[1].device_id, "hostb/sim1");

  // Filter by text: '/', "sim1", Enter.
  apply_key(st, Key::kChar, '/', rows);
  for (char c : std::string("SIM1")) apply_key(st, Key::kChar, c, rows);
  apply_key(st, Key::kEnter, 0, rows);
  EXPECT_FALSE(st.editing_filter);
  rows = visible_rows(st, all);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].device_id, "hostb/sim1");
  apply_key(st, Key::kChar, '/', rows);
  apply_key(st, Key::kEscape, 0, rows);
  rows = visible_rows(st, all);
  EXPECT_EQ(rows.size(), 2u);

  // Select the second row and open the detail pane.
  apply_key(st, Key::kDown, 0, rows);
  EXPECT_EQ(st.selected, "hostb/sim1");
  apply_key(st, Key::kEnter, 0, rows);
  EXPECT_TRUE(st.detail);
  const auto lines = render(st, rows, 80, 24, FrameStyle{false, "t"});
  std::string text;
  for (const auto& l : lines) text += l + "\n";
  EXPECT_NE(text.find(">hostb/sim1"), std::string::npos) << text;
  EXPECT_NE(text.find("firmware 1.1.0+beef"), std::string::npos) << text;
  for (const auto& l : lines) EXPECT_LE(visible_width(l), 80) << l;
  EXPECT_NE(text.find("9.806"), std::string::npos) << "raw accelerometer\n" << text;
  EXPECT_NE(text.find("no raw_mag yet"), std::string::npos) << text;
  EXPECT_EQ(lines.size(), 24u);
  apply_key(st, Key::kEscape, 0, rows);
  EXPECT_FALSE(st.detail);
  EXPECT_FALSE(apply_key(st, Key::kChar, 'q', rows));

  // --device by name.
  ViewState only;
  only.device = "sim0";
  rows = visible_rows(only, all);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].device_id, "hosta/sim0");
}

TEST(TopView, DecodesKeys) {
  const auto k = decode_keys("\x1b[A\x1b[Bq\r\x1b\x1b[5~\x1bOH/\x7f");
  ASSERT_EQ(k.size(), 9u);
  EXPECT_EQ(k[0].key, Key::kUp);
  EXPECT_EQ(k[1].key, Key::kDown);
  EXPECT_EQ(k[2].key, Key::kChar);
  EXPECT_EQ(k[2].c, 'q');
  EXPECT_EQ(k[3].key, Key::kEnter);
  EXPECT_EQ(k[4].key, Key::kEscape);
  EXPECT_EQ(k[5].key, Key::kPageUp);
  EXPECT_EQ(k[6].key, Key::kHome);
  EXPECT_EQ(k[7].c, '/');
  EXPECT_EQ(k[8].key, Key::kBackspace);
}

TEST(TopView, PlainSnapshotHasOneTokenPerField) {
  FleetModel m;
  auto rows = fleet(m, Clock::now(), "odd id/with space");
  const std::string text = snapshot_text(rows);
  EXPECT_EQ(text.find('\x1b'), std::string::npos);
  std::istringstream in(text);
  std::string line;
  std::vector<std::vector<std::string>> table;
  while (std::getline(in, line)) {
    std::istringstream f(line);
    std::vector<std::string> tokens;
    for (std::string t; f >> t;) tokens.push_back(t);
    table.push_back(tokens);
  }
  ASSERT_EQ(table.size(), 4u) << text;
  EXPECT_EQ(table[0][0], "device_id");
  EXPECT_EQ(table[0][1], "link_state");
  for (const auto& t : table) EXPECT_EQ(t.size(), table[0].size()) << text;
  EXPECT_EQ(table[1][0], "hosta/sim0");
  EXPECT_EQ(table[1][1], "STREAMING");
  EXPECT_EQ(table[2][0], "hostb/sim1");
  EXPECT_EQ(table[2][1], "DISCONNECTED");
  EXPECT_EQ(table[3][0], "odd?id/with?space");
}

TEST(TopView, JsonSnapshotUsesIdlNames) {
  FleetModel m;
  const auto j = nlohmann::json::parse(snapshot_json(fleet(m, Clock::now())));
  ASSERT_TRUE(j.is_array());
  ASSERT_EQ(j.size(), 2u);
  EXPECT_EQ(j[0]["device_id"], "hosta/sim0");
  EXPECT_EQ(j[0]["link_state"], "STREAMING");
  EXPECT_EQ(j[0]["calibration_state"], "LOADED");
  EXPECT_EQ(j[0]["source"], "HOST");
  EXPECT_DOUBLE_EQ(j[0]["heading_magnetic_deg"].get<double>(), 110.0);
  EXPECT_DOUBLE_EQ(j[0]["heading_true_deg"].get<double>(), 113.0);
  EXPECT_DOUBLE_EQ(j[0]["imu_rate_hz"].get<double>(), 224.2);
  EXPECT_TRUE(j[0]["mag_received_hz"].get<double>() == 0.0);
  EXPECT_TRUE(j[0]["temperature_c"].is_null()) << "no Environment sample";
  EXPECT_DOUBLE_EQ(j[0]["crc_errors_per_s"].get<double>(), 2.0);
  EXPECT_EQ(j[0]["crc_errors"], 4);
  EXPECT_EQ(j[0]["firmware_version"], "1.1.0+beef");
}

TEST(TopModel, RatesAgeStoppedAndGone) {
  FleetModel m;
  const auto t0 = Clock::now();
  {
    auto lock = m.lock();
    compass_msg_RawImu imu{};
    set(imu.device_id, "h/sim0");
    for (int i = 0; i < 600; ++i) {  // 200 Hz for 3 s, arriving here in batches of 10
      imu.host_receive_time_ns = 1'000'000'000 + i * 5'000'000LL;
      m.on_imu_locked(imu, t0 + (i / 10) * 50ms);
    }
  }
  auto v = m.snapshot(t0 + 3s);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_NEAR(v[0].received_hz[static_cast<int>(Stream::kImu)], 200.0, 1.0);
  EXPECT_NEAR(v[0].sample_age_s, 0.05, 1e-3);
  EXPECT_FALSE(v[0].stopped);
  EXPECT_FALSE(v[0].has_status);
  EXPECT_TRUE(std::isnan(v[0].crc_errors_per_s));
  // A young stream: 0.5 s at 200 Hz reads 200 Hz, not a quarter of it.
  FleetModel young;
  {
    auto lock = young.lock();
    compass_msg_RawImu imu{};
    set(imu.device_id, "h/sim1");
    for (int i = 0; i < 100; ++i) {
      imu.host_receive_time_ns = i * 5'000'000LL;
      young.on_imu_locked(imu, t0 + i * 5ms);
    }
  }
  EXPECT_NEAR(young.snapshot(t0 + 500ms)[0].received_hz[static_cast<int>(Stream::kImu)], 200.0, 1.0);
  // Nothing for 2.5 s: stopped, and the rate falls.
  v = m.snapshot(t0 + 5500ms);
  EXPECT_TRUE(v[0].stopped);
  EXPECT_NEAR(v[0].received_hz[static_cast<int>(Stream::kImu)], 0.0, 1e-9);
  {
    auto lock = m.lock();
    m.on_gone_locked("h/sim0");
  }
  EXPECT_EQ(m.size(), 0u);
}

}  // namespace
}  // namespace compass::top

namespace compass::top {
namespace {

// A device_id is outside input: escape sequences in it must not reach the terminal.
TEST(TopView, EscapesInADeviceIdAreNotPassedOn) {
  FleetModel m;
  const auto rows = visible_rows(ViewState{}, fleet(m, Clock::now(), "evil\x1b[2J\x1b]0;title\x07/sim9"));
  for (bool colour : {false, true}) {
    for (const auto& l : render(ViewState{}, rows, 120, 24, FrameStyle{colour, "t"})) {
      EXPECT_EQ(l.find("\x1b[2J"), std::string::npos) << l;
      EXPECT_EQ(l.find("\x1b]"), std::string::npos) << l;
      EXPECT_EQ(l.find('\x07'), std::string::npos) << l;
    }
  }
  EXPECT_EQ(snapshot_text(rows).find('\x1b'), std::string::npos);
  EXPECT_NE(snapshot_text(rows).find("evil?[2J?]0;title?/sim9"), std::string::npos) << snapshot_text(rows);
}

}  // namespace
}  // namespace compass::top
