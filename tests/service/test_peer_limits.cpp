// The bounded bookkeeping behind compassd's defences against peers: a bounded map forgets its
// oldest entries and counts them, log lines are limited per kind with the held-back count carried
// forward, commands are charged to their client and their device, a rate set that silences a
// device is refused, other daemons' names lapse, and a Cyclone profile is told apart as
// loopback-only or secured.
#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "bridge/bridge_domain.hpp"

#include "service/bounded_map.hpp"
#include "service/command_guard.hpp"
#include "service/config.hpp"
#include "service/dds_log_sink.hpp"
#include "service/dds_profile_check.hpp"
#include "service/log_limiter.hpp"
#include "service/peer_device_names.hpp"

using namespace compass::service;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

TEST(BoundedMap, ForgetsTheOldestAndCountsIt) {
  std::vector<int> evicted;
  BoundedMap<int, int> m(3, [&](const int& k, int&) { evicted.push_back(k); });
  for (int i = 0; i < 3; ++i) m.touch(i) = i * 10;
  m.touch(0);  // 0 becomes the newest: 1 is now the oldest
  m.touch(3) = 30;
  EXPECT_EQ(evicted, std::vector<int>{1});
  EXPECT_EQ(m.size(), 3u);
  EXPECT_EQ(m.find(1), nullptr);
  ASSERT_NE(m.find(0), nullptr);
  EXPECT_EQ(*m.find(0), 0);
  for (int i = 100; i < 10100; ++i) m.touch(i);
  EXPECT_EQ(m.size(), 3u);
  EXPECT_EQ(m.evicted(), 10001u);
}

TEST(LogLimiter, BurstThenOnePerPeriodWithTheHeldBackCount) {
  LogLimiter l({/*burst=*/3.0, /*period=*/1000ms, /*max_kinds=*/8});
  const auto t0 = Clock::now();
  int out = 0;
  for (int i = 0; i < 100; ++i) out += l.admit("a", t0).has_value();
  EXPECT_EQ(out, 3);
  EXPECT_TRUE(l.admit("b", t0).has_value()) << "kinds have their own budgets";
  const auto next = l.admit("a", t0 + 1000ms);
  ASSERT_TRUE(next.has_value());
  EXPECT_EQ(*next, 97u);
  EXPECT_FALSE(l.admit("a", t0 + 1100ms).has_value());
  EXPECT_EQ(l.held_back(), 98u);
  // A flood that stops still leaves its count: the periodic summary takes it once its budget allows.
  EXPECT_TRUE(l.take_held(t0 + 1200ms).empty());
  const auto held = l.take_held(t0 + 2500ms);
  ASSERT_EQ(held.size(), 1u);
  EXPECT_EQ(held[0].first, "a");
  EXPECT_EQ(held[0].second, 1u);
  // Kinds are bounded too: inventing kinds cannot grow it.
  for (int i = 0; i < 1000; ++i) (void)l.admit(fmt::format("k{}", i), t0);
}

TEST(CommandGuard, ChargesClientAndDeviceBudgets) {
  CommandLimits lim;
  lim.per_client_hz = 1.0;
  lim.per_client_burst = 2.0;
  lim.per_device_hz = 1.0;
  lim.per_device_burst = 5.0;
  lim.max_clients = 4;
  CommandGuard g(lim);
  const auto t0 = Clock::now();
  EXPECT_EQ(g.admit("c1", "d", t0), CommandVerdict::kAccept);
  EXPECT_EQ(g.admit("c1", "d", t0), CommandVerdict::kAccept);
  EXPECT_EQ(g.admit("c1", "d", t0), CommandVerdict::kClientOverBudget);
  // New client ids get fresh client budgets, but the device's budget holds.
  int accepted = 0;
  for (int i = 0; i < 20; ++i) accepted += g.admit(fmt::format("x{}", i), "d", t0) == CommandVerdict::kAccept;
  EXPECT_EQ(accepted, 2);  // 5 for the device, 3 spent above (the refused one was charged too)
  EXPECT_EQ(g.admit("c1", "d", t0 + 1s), CommandVerdict::kAccept);
  EXPECT_EQ(g.admit("c1", "other", t0), CommandVerdict::kAccept) << "devices have their own budgets";
  EXPECT_GE(g.counters().clients_forgotten, 15u);
  EXPECT_EQ(g.counters().device_over_budget, 18u);
  int answered = 0;
  for (int i = 0; i < 100; ++i) answered += g.admit_refusal_reply("d", t0);
  EXPECT_EQ(answered, static_cast<int>(lim.refusal_replies_burst));
  EXPECT_EQ(g.counters().refusals_unanswered, 100u - static_cast<unsigned>(lim.refusal_replies_burst));
}

TEST(CommandGuard, RateSetsThatSilenceTheDeviceAreRefused) {
  EXPECT_EQ(rates_refusal(224.2, 100, 100, 10, 1), "");
  EXPECT_EQ(rates_refusal(0, 0, 0, 0, 1), "");
  EXPECT_EQ(rates_refusal(0, 0, 10, 0, 0), "");
  EXPECT_NE(rates_refusal(0, 0, 0, 0, 0), "");
  EXPECT_NE(rates_refusal(224.2, 100, 0, 10, 0).find("attitude and status"), std::string::npos);
  EXPECT_NE(rates_refusal(-1, 0, 10, 0, 1), "");
  EXPECT_NE(rates_refusal(0, 0, std::nan(""), 0, 1), "");
  EXPECT_NE(rates_refusal(0, 0, 700, 0, 1), "");
}

TEST(CommandGuard, SenderDescribedAsAuthenticatedOnlyOnASecuredDomain) {
  WriterIdentity who{"0102", "0304", "alice"};
  EXPECT_EQ(describe_sender(who, "ctl:1", true), "identity alice (client_id ctl:1, writer 0102)");
  EXPECT_EQ(describe_sender(who, "ctl:1", false), "client_id ctl:1 (claimed, unauthenticated; writer 0102)");
  who.partition_name.clear();
  EXPECT_EQ(describe_sender(who, "ctl:1", true), "client_id ctl:1 (claimed, unauthenticated; writer 0102)");
}

TEST(PeerDeviceNames, OtherDaemonsNamesLapseAndStayBounded) {
  PeerDeviceNames n(4, 15s);
  const auto t0 = Clock::now();
  n.seen("sim0", "hostb:12", t0);
  EXPECT_TRUE(n.taken_elsewhere("sim0", t0 + 10s));
  EXPECT_FALSE(n.taken_elsewhere("sim", t0)) << "a prefix is not the name";
  EXPECT_FALSE(n.taken_elsewhere("sim1", t0));
  EXPECT_FALSE(n.taken_elsewhere("sim0", t0 + 16s));
  for (int i = 0; i < 100; ++i) n.seen(fmt::format("x{}", i), "p", t0);
  EXPECT_EQ(n.size(), 4u);
  EXPECT_EQ(n.forgotten(), 97u);
}

namespace {
std::string write_profile(const std::string& name, const std::string& xml) {
  const auto p = std::filesystem::temp_directory_path() / fmt::format("{}-{}.xml", name, getpid());
  std::ofstream(p) << xml;
  return "file://" + p.string();
}
}  // namespace

TEST(DdsProfileCheck, LoopbackOnlyAndSecuredAreToldApart) {
  const std::string lo = "file://" COMPASS_SOURCE_DIR "/deploy/cyclonedds/loopback.xml";
  const std::string lan = "file://" COMPASS_SOURCE_DIR "/deploy/cyclonedds/lan.xml";
  EXPECT_TRUE(assess_cyclone_config(lo).loopback_only);
  EXPECT_FALSE(assess_cyclone_config(lo).secured);
  EXPECT_FALSE(assess_cyclone_config(lan).loopback_only);
  EXPECT_TRUE(assess_cyclone_config(std::string(inline_loopback_profile())).loopback_only);
  EXPECT_TRUE(assess_cyclone_config(lo + ",<Internal><WriterLingerDuration>50 ms</WriterLingerDuration></Internal>")
                  .loopback_only);
  EXPECT_FALSE(assess_cyclone_config("").loopback_only) << "Cyclone's default uses every interface";
  EXPECT_FALSE(assess_cyclone_config(lo + ",<General><Interfaces><NetworkInterface name=\"eth0\"/></Interfaces></General>")
                   .loopback_only);
  EXPECT_FALSE(assess_cyclone_config("file:///nonexistent/profile.xml").loopback_only);
  EXPECT_EQ(assess_cyclone_config("file:///nonexistent/profile.xml").unreadable.size(), 1u);
  const std::string commented = write_profile(
      "commented", "<CycloneDDS><Domain><General><Interfaces><NetworkInterface address=\"127.0.0.1\"/>"
                   "<!-- <NetworkInterface name=\"eth0\"/> --></Interfaces></General></Domain></CycloneDDS>");
  EXPECT_TRUE(assess_cyclone_config(commented).loopback_only);
  const std::string secured = write_profile(
      "secured", "<CycloneDDS><Domain><General><Interfaces><NetworkInterface name=\"eth0\"/></Interfaces></General>"
                 "<Security><Authentication><Library path=\"dds_security_auth\"/></Authentication></Security>"
                 "</Domain></CycloneDDS>");
  EXPECT_TRUE(assess_cyclone_config(secured).secured);
  EXPECT_FALSE(assess_cyclone_config(secured).loopback_only);
  EXPECT_EQ(security_profile_uri("/etc/compassd/pki/bow/"), "file:///etc/compassd/pki/bow/cyclonedds.xml");
}

TEST(Config, SecurityDirectoryAndUnauthenticatedCommands) {
  auto ok = parse_config_text("[dds]\nsecurity = \"/etc/compassd/pki/bow\"\n[commands]\nenabled = true\n"
                              "allow_unauthenticated = true\n",
                              "t.toml", "h");
  ASSERT_TRUE(ok.config) << (ok.errors.empty() ? "" : ok.errors[0]);
  EXPECT_EQ(ok.config->dds.security_dir, "/etc/compassd/pki/bow");
  EXPECT_TRUE(ok.config->commands_allow_unauthenticated);
  EXPECT_FALSE(parse_config_text("", "t.toml", "h").config->commands_allow_unauthenticated);
  auto both = parse_config_text("[dds]\nprofile = \"file:///x.xml\"\nsecurity = \"/p/bow\"\n", "t.toml", "h");
  ASSERT_EQ(both.errors.size(), 1u);
  EXPECT_NE(both.errors[0].find("t.toml:3:"), std::string::npos) << both.errors[0];
  EXPECT_NE(both.errors[0].find("dds.security"), std::string::npos) << both.errors[0];
  auto relative = parse_config_text("[dds]\nsecurity = \"pki/bow\"\n", "t.toml", "h");
  ASSERT_EQ(relative.errors.size(), 1u);
  EXPECT_NE(relative.errors[0].find("not an absolute path"), std::string::npos) << relative.errors[0];
}

TEST(DdsLogSink, CycloneWarningsGoThroughSpdlogWithoutItsHeader) {
  auto stream = std::make_shared<std::ostringstream>();
  auto sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(*stream);
  auto previous = spdlog::default_logger();
  spdlog::set_default_logger(std::make_shared<spdlog::logger>("capture", sink));
  spdlog::set_pattern("%v");
  install_dds_log_sink();
  {
    // A deprecated element makes Cyclone warn while it reads the configuration (loopback only).
    compass::bridge::BridgeDomainSettings s;
    s.domain_id = static_cast<dds_domainid_t>(20 + getpid() % 200);
    s.cyclone_config =
        "<General><NetworkInterfaceAddress>127.0.0.1</NetworkInterfaceAddress><AllowMulticast>false</AllowMulticast>"
        "</General><Discovery><ParticipantIndex>auto</ParticipantIndex><Peers><Peer address=\"127.0.0.1\"/></Peers>"
        "</Discovery>";
    compass::bridge::BridgeDomain domain(s);
  }
  spdlog::set_default_logger(previous);
  const std::string text = stream->str();
  EXPECT_NE(text.find("cyclone dds: "), std::string::npos) << text;
  EXPECT_NE(text.find("'NetworkInterfaceAddress': deprecated element"), std::string::npos) << text;
  EXPECT_EQ(text.find("cyclone dds: config: //CycloneDDS/Domain/General"), 0u) << "Cyclone's header kept: " << text;
}

TEST(DdsLogSink, ATracingProfileWritesNothingRawToStderr) {
  // Cyclone's trace with output to stderr, as deploy/cyclonedds/lan.xml and compass-pki's profiles
  // have it: with the sink installed, none of its lines (header "1797488847.379830 [0] thread:")
  // may reach stderr around compassd's log.
  install_dds_log_sink();
  char path[] = "/tmp/compass-stderr-XXXXXX";
  const int capture = ::mkstemp(path);
  ASSERT_GE(capture, 0);
  std::fflush(stderr);
  const int saved = ::dup(STDERR_FILENO);
  ::dup2(capture, STDERR_FILENO);
  {
    compass::bridge::BridgeDomainSettings s;
    s.domain_id = static_cast<dds_domainid_t>(20 + getpid() % 200);
    s.cyclone_config = std::string(inline_loopback_profile()) +
                       "<Tracing><Verbosity>config</Verbosity><OutputFile>stderr</OutputFile></Tracing>";
    compass::bridge::BridgeDomain domain(s);
  }
  std::fflush(stderr);
  ::dup2(saved, STDERR_FILENO);
  ::close(saved);
  ::close(capture);
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  std::remove(path);
  std::istringstream lines(text.str());
  for (std::string line; std::getline(lines, line);) {
    const auto bracket = line.find(" [");
    const bool cyclone_header = !line.empty() && std::isdigit(static_cast<unsigned char>(line[0])) &&
                                bracket != std::string::npos && bracket < 24 && line.find('.') < bracket;
    EXPECT_FALSE(cyclone_header) << line;
  }
}
