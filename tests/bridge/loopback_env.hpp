// Puts every DDS participant of the test on the loopback profile (the network rule), before any
// participant exists, and gives each test process its own domain id so parallel ctest runs do not
// see each other's samples.
#pragma once

#include <gtest/gtest.h>

#include <memory>

#include "bridge/bridge_domain.hpp"

#include <cstdlib>
#include <string>
#include <unistd.h>

namespace compass::test {

inline void use_loopback_dds() {
  const std::string uri = std::string("file://") + COMPASS_SOURCE_DIR + "/deploy/cyclonedds/loopback.xml";
  setenv("CYCLONEDDS_URI", uri.c_str(), 1);
}

// A domain id in 1..200 from the pid: tests running side by side under ctest -j2 stay apart.
inline dds_domainid_t test_domain() { return static_cast<dds_domainid_t>(1 + getpid() % 200); }

inline bridge::BridgeDomainSettings test_domain_settings() {
  return bridge::BridgeDomainSettings{.domain_id = test_domain(), .cyclone_config = {}};
}

// A fixture whose every test has a participant of its own on the loopback profile and the
// process's domain (made in SetUp, so a failed participant fails the test, not the program).
class LoopbackDomainTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { use_loopback_dds(); }
  void SetUp() override { domain_ = std::make_unique<bridge::BridgeDomain>(test_domain_settings()); }
  std::unique_ptr<bridge::BridgeDomain> domain_;
};

}  // namespace compass::test
