#pragma once
// Shared set-up of the fault tests: real hvss-server / hvss-client processes on real DDS, on a
// domain id and session of their own (derived from the test process's PID, so CTest may run
// tests in parallel), loopback only. CYCLONEDDS_URI is removed from the test's environment, so a
// child uses the programs' embedded loopback config unless a test hands it a config made from
// deploy/cyclonedds/loopback.xml (lossy_config()).

#include "tests/support/child_process.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

namespace hvss::testing {

inline const std::string kScene = std::string(HVSS_SOURCE_DIR) + "/scenes/kidney_tumor.pbtxt";

class FaultTest : public ::testing::Test {
 protected:
  void SetUp() override {
    unsetenv("CYCLONEDDS_URI");  // children inherit: embedded loopback config only
    dir_ = std::filesystem::temp_directory_path() / ("hvss_fault_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir_);
    // Cyclone's default port mapping allows domain ids up to ~230; the integration tests use
    // 1..200 and the DDS unit tests 100..199: the session name keeps any collision apart.
    domain_ = std::to_string(1 + getpid() % 200);
    session_ = "fault-" + std::to_string(getpid());
  }
  void TearDown() override {
    // Kept for a look when a test failed, or when HVSS_KEEP_FAULT_DIR is set.
    if (!HasFailure() && std::getenv("HVSS_KEEP_FAULT_DIR") == nullptr)
      std::filesystem::remove_all(dir_);
  }

  std::vector<std::string> server_args(const std::string& duration) const {
    return {"--scene", kScene, "--domain", domain_, "--session", session_, "--duration", duration};
  }
  std::vector<std::string> client_args(const std::string& duration) const {
    return {"--device", "sim",       "--server", "--scene",    kScene,  "--domain",
            domain_,    "--session", session_,   "--duration", duration};
  }

  // A Cyclone config that is deploy/cyclonedds/loopback.xml (interface lo, no multicast) plus
  // Cyclone's own transmit-loss injection: `per_mille` of the packets this process sends are
  // dropped (Internal/Test/XmitLossiness). Returns the CYCLONEDDS_URI value naming it.
  std::string lossy_config(int per_mille) const {
    const auto base = read_text(std::string(HVSS_SOURCE_DIR) + "/deploy/cyclonedds/loopback.xml");
    const auto end = base.find("</Domain>");
    EXPECT_NE(end, std::string::npos) << "loopback.xml changed shape";
    EXPECT_NE(base.find("<NetworkInterface name=\"lo\"/>"), std::string::npos);
    EXPECT_NE(base.find("<AllowMulticast>false</AllowMulticast>"), std::string::npos);
    const std::string xml = base.substr(0, end) + "    <Internal><Test><XmitLossiness>" +
                            std::to_string(per_mille) + "</XmitLossiness></Test></Internal>\n  " +
                            base.substr(end);
    const auto file = dir_ / ("lossy_" + std::to_string(per_mille) + ".xml");
    std::ofstream(file) << xml;
    return "file://" + file.string();
  }

  std::filesystem::path dir_;
  std::string domain_, session_;
};

}  // namespace hvss::testing
