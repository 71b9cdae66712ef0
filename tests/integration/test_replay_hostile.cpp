// compass-replay against damaged captures: a timestamp that jumps by 10^18 ns (or to the ends of
// int64) is played as a bounded pause and counted instead of stalling playback; a truncated or
// corrupt record plays what came before it and exits 2 with one message per line; a header whose
// JSON does not parse is refused.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>

#include "child_process.hpp"
#include "bridge/capture/capture.hpp"
#include "test_env.hpp"

using namespace compass::test;
using namespace compass::capture;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {
struct Played {
  int exit_code = -1;
  std::string out, err;
  double seconds = 0.0;
};

Played replay(const std::string& dir, const std::string& file, const std::string& speed) {
  const auto start = std::chrono::steady_clock::now();
  ChildProcess p({kBin + "/compass-replay", "--stdout", "--speed", speed, file}, dir + "/out", dir + "/err");
  const auto st = p.wait(60s);
  Played r;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.exit_code = st && WIFEXITED(*st) ? WEXITSTATUS(*st) : -1;
  r.out = read_file(dir + "/out");
  r.err = read_file(dir + "/err");
  return r;
}

void write_capture(const std::string& path, const std::vector<std::pair<std::int64_t, std::string>>& rx) {
  CaptureWriter w;
  std::string error;
  ASSERT_TRUE(w.open(path, R"({"device":"sim0"})", error)) << error;
  for (const auto& [t, bytes] : rx) {
    ASSERT_TRUE(w.write(CaptureRecordKind::kRx, t, {reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()}));
  }
}

void append(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::app) << bytes;
}
}  // namespace

TEST(ReplayHostile, HugeTimeStepsArePlayedAsTheBoundAndCounted) {
  const std::string dir = scratch_dir("replay-steps");
  const std::string file = dir + "/steps.ccap";
  constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max(), kMin = std::numeric_limits<std::int64_t>::min();
  write_capture(file, {{0, "a"}, {1'000'000'000'000'000'000, "b"}, {1'000'000'000'000'000'001, "c"}, {kMin, "d"},
                       {kMax, "e"}, {5, "f"}});
  // At speed 100 every bounded gap takes 0.1 s; unbounded, the first alone would take 317 years.
  const Played r = replay(dir, file, "100");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "abcdef");
  EXPECT_NE(r.err.find("compass-replay: 2 gap(s) between records longer than 10 s played as 10 s"), std::string::npos) << r.err;
  EXPECT_GT(r.seconds, 0.18);
  EXPECT_LT(r.seconds, 20.0);
  fs::remove_all(dir);
}

TEST(ReplayHostile, TruncatedOrCorruptRecordsExit2WithOneMessagePerLine) {
  const std::string dir = scratch_dir("replay-damaged");
  const std::string truncated = dir + "/truncated.ccap", corrupt = dir + "/corrupt.ccap", short_head = dir + "/short.ccap";
  write_capture(truncated, {{1, "good"}});
  std::string head(16, '\0');
  head[0] = 1;           // RX
  head[4] = 100;         // 100 data bytes, of which only 3 follow
  append(truncated, head + "cut");
  write_capture(corrupt, {{1, "good"}});
  std::string bad(16, '\0');
  bad[0] = 9;  // no such kind
  append(corrupt, bad + "junk");
  write_capture(short_head, {{1, "good"}});
  append(short_head, std::string(7, '\x01'));
  const std::pair<std::string, std::string> cases[] = {
      {truncated, "truncated record at byte 53 (3 of 100 data bytes)"},
      {corrupt, "corrupt record at byte 53 (kind 9, length 0)"},
      {short_head, "truncated record header at byte 53 (7 of 16 bytes)"}};
  for (const auto& [file, message] : cases) {
    const Played r = replay(dir, file, "0");
    EXPECT_EQ(r.exit_code, 2) << file << "\n" << r.err;
    EXPECT_EQ(r.out, "good") << file;
    const auto ls = lines_of(r.err);
    std::size_t matching = 0;
    for (const auto& l : ls) {
      EXPECT_EQ(l.rfind("compass-replay: ", 0), 0u) << "a message glued to another: " << l;
      EXPECT_EQ(l.find("compass-replay:", 1), std::string::npos) << "two messages on one line: " << l;
      if (l.find(message) != std::string::npos) ++matching;
    }
    EXPECT_EQ(matching, 1u) << r.err;
  }
  fs::remove_all(dir);
}

TEST(ReplayHostile, AHeaderThatIsNotJsonIsRefused) {
  const std::string dir = scratch_dir("replay-header");
  const std::string file = dir + "/header.ccap";
  {
    std::ofstream out(file, std::ios::binary);
    out.write(kCaptureMagic, 8);
    const std::uint8_t version_and_length[8] = {1, 0, 0, 0, 4, 0, 0, 0};
    out.write(reinterpret_cast<const char*>(version_and_length), 8);
    out << "\xff\xff\xff\xff";
  }
  const Played r = replay(dir, file, "0");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(r.out.empty());
  EXPECT_NE(r.err.find("the header is not a JSON object"), std::string::npos) << r.err;
  fs::remove_all(dir);
}
