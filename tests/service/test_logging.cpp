// compassd's logger: level names in any case and nothing else; the journal is recognised only
// through the stream $JOURNAL_STREAM names, so a copied variable does not divert stderr.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <string>

#include "service/logging.hpp"

using namespace compass::service;

TEST(Logging, DocumentedLevelNamesInAnyCase) {
  EXPECT_EQ(parse_log_level("warn"), spdlog::level::warn);
  EXPECT_EQ(parse_log_level("WARN"), spdlog::level::warn);
  EXPECT_EQ(parse_log_level("Debug"), spdlog::level::debug);
  EXPECT_EQ(parse_log_level("error"), spdlog::level::err);
  EXPECT_EQ(parse_log_level("OFF"), spdlog::level::off);
  EXPECT_FALSE(parse_log_level("loud"));
  EXPECT_FALSE(parse_log_level(""));
  EXPECT_FALSE(parse_log_level("info "));
}

TEST(Logging, JournalStreamMustNameThisDescriptor) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  struct stat st {};
  ASSERT_EQ(fstat(fileno(f), &st), 0);
  const std::string mine = std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino);
  EXPECT_TRUE(is_journal_stream(mine.c_str(), fileno(f)));
  EXPECT_FALSE(is_journal_stream((std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino + 1)).c_str(), fileno(f)));
  EXPECT_FALSE(is_journal_stream((mine + "x").c_str(), fileno(f)));
  EXPECT_FALSE(is_journal_stream("", fileno(f)));
  EXPECT_FALSE(is_journal_stream(nullptr, fileno(f)));
  std::fclose(f);
}
