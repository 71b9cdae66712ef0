// Capture files: what is written is read back record for record; a truncated tail and a foreign
// file are reported, not misread.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "bridge/capture/capture.hpp"

using namespace compass::capture;

namespace {
std::string temp_file(const char* name) {
  return (std::filesystem::temp_directory_path() / (std::to_string(getpid()) + name)).string();
}
}  // namespace

TEST(Capture, RoundTrip) {
  const std::string path = temp_file("-rt.ccap");
  std::string err;
  {
    CaptureWriter w;
    ASSERT_TRUE(w.open(path, R"({"device":"sim0"})", err)) << err;
    const std::vector<std::uint8_t> rx = {0x00, 0x05, 0x01, 0x02, 0x00};
    const std::string ev = "opened";
    ASSERT_TRUE(w.write(CaptureRecordKind::kEvent, 100, {reinterpret_cast<const std::uint8_t*>(ev.data()), ev.size()}));
    ASSERT_TRUE(w.write(CaptureRecordKind::kRx, 1'700'000'000'123'456'789, rx));
    ASSERT_TRUE(w.write(CaptureRecordKind::kTx, -5, {}));
  }
  CaptureReader r;
  ASSERT_TRUE(r.open(path, err)) << err;
  EXPECT_EQ(r.header_json(), R"({"device":"sim0"})");
  auto a = r.next();
  ASSERT_TRUE(a);
  EXPECT_EQ(a->kind, CaptureRecordKind::kEvent);
  EXPECT_EQ(std::string(a->data.begin(), a->data.end()), "opened");
  auto b = r.next();
  ASSERT_TRUE(b);
  EXPECT_EQ(b->kind, CaptureRecordKind::kRx);
  EXPECT_EQ(b->host_ns, 1'700'000'000'123'456'789);
  EXPECT_EQ(b->data, (std::vector<std::uint8_t>{0x00, 0x05, 0x01, 0x02, 0x00}));
  auto c = r.next();
  ASSERT_TRUE(c);
  EXPECT_EQ(c->host_ns, -5);
  EXPECT_TRUE(c->data.empty());
  EXPECT_FALSE(r.next());
  EXPECT_FALSE(r.truncated());
  std::filesystem::remove(path);
}

TEST(Capture, TruncatedTailAndForeignFiles) {
  const std::string path = temp_file("-tr.ccap");
  std::string err;
  {
    CaptureWriter w;
    ASSERT_TRUE(w.open(path, "{}", err));
    const std::vector<std::uint8_t> rx(100, 0x42);
    ASSERT_TRUE(w.write(CaptureRecordKind::kRx, 1, rx));
    ASSERT_TRUE(w.write(CaptureRecordKind::kRx, 2, rx));
  }
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 10);
  CaptureReader r;
  ASSERT_TRUE(r.open(path, err));
  EXPECT_TRUE(r.next());
  EXPECT_FALSE(r.next());
  EXPECT_TRUE(r.truncated());

  std::ofstream(path, std::ios::trunc) << "not a capture";
  CaptureReader foreign;
  EXPECT_FALSE(foreign.open(path, err));
  EXPECT_NE(err.find("bad magic"), std::string::npos);
  std::filesystem::remove(path);
}
