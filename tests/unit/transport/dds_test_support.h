#pragma once
// Shared set-up of the DDS tests: own domain id and partition per process (CTest runs tests in
// parallel, each test case in its own process), and the loopback guard: every test makes sure the
// embedded loopback config is in effect before it creates any DDS entity, so no test ever sends
// discovery traffic off the machine, whatever the caller's environment says.

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <functional>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "common/transport/dds_config.h"

namespace hvss::transport::testing {

inline uint32_t test_domain_id() { return 100 + static_cast<uint32_t>(getpid() % 100); }

inline std::string test_session(const std::string& name) {
  return "hvss_test_" + std::to_string(getpid()) + "_" + name;
}

class DdsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // Tests never depend on the caller's CYCLONEDDS_URI: the embedded loopback config only.
    unsetenv("CYCLONEDDS_URI");
    const DdsConfig cfg = resolve_dds_config();
    ASSERT_EQ(cfg.source, ConfigSource::kEmbeddedLoopback);
    ASSERT_NE(cfg.config.find("<NetworkInterface name=\"lo\"/>"), std::string::npos);
    ASSERT_NE(cfg.config.find("<AllowMulticast>false</AllowMulticast>"), std::string::npos);
  }
};

// Polls pred every millisecond until it holds or the timeout passes.
inline bool eventually(const std::function<bool()>& pred,
                       std::chrono::milliseconds timeout = std::chrono::seconds(5)) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

}  // namespace hvss::transport::testing
