// The protocol sources compile for the STM32F103 (Cortex-M3, no FPU) freestanding, without
// exceptions or RTTI, and the objects reference no heap, exception or RTTI symbols.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "run_command.hpp"

namespace {

const std::string kSource = COMPASS_SOURCE_DIR;

bool have(const char* tool) { return std::system((std::string("command -v ") + tool + " >/dev/null 2>&1").c_str()) == 0; }

std::string run(const std::string& cmd, int* status) {
  const auto c = compass::test::run_command(cmd + " 2>&1");
  *status = c.wait_status;
  return c.out;
}

TEST(ArmBuild, ProtocolCompilesForCortexM3WithoutHeapExceptionsOrRtti) {
  if (!have("arm-none-eabi-g++")) GTEST_SKIP() << "arm-none-eabi-g++ not installed";
  const auto dir = std::filesystem::temp_directory_path() / ("compass_arm_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const char* sources[] = {"firmware/protocol/crc32c.cpp", "firmware/protocol/cobs.cpp", "firmware/protocol/codec.cpp", "tests/protocol/arm_profiles.cpp",
                           "tests/protocol/arm_instantiate.cpp"};
  for (const char* src : sources) {
    const std::string obj = (dir / std::filesystem::path(src).filename()).string() + ".o";
    int status = 0;
    const std::string out =
        run("arm-none-eabi-g++ -mcpu=cortex-m3 -mthumb -fno-exceptions -fno-rtti -ffreestanding -std=c++17 -Os "
            "-Wall -Wextra -Wpedantic -Werror -I" + kSource + "/firmware -c " + kSource + "/" + src + " -o " + obj,
            &status);
    ASSERT_EQ(status, 0) << src << ":\n" << out;
    const std::string syms = run("arm-none-eabi-nm -u " + obj, &status);
    ASSERT_EQ(status, 0) << syms;
    for (const char* bad : {"malloc", "free", "_Znw", "_Zdl", "_Zna", "_Zda", "__cxa_", "_ZTI", "__gxx_personality"})
      EXPECT_EQ(syms.find(bad), std::string::npos) << src << " references " << bad << ":\n" << syms;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
