// security_config_xml (common/transport/security_config.h): the <Security> fragment names every
// file of the folder by absolute file: URI and the three plugins by absolute path, and a missing
// file is named instead of leaving Cyclone to fail without saying which.

#include "common/transport/security_config.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace hvss::transport {
namespace {

namespace fs = std::filesystem;

class SecurityConfig : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("hvss_secconf_" + std::to_string(getpid()));
    fs::create_directories(dir_);
    for (const auto& n : security_file_names()) std::ofstream(dir_ / n) << "x";
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(SecurityConfig, NamesEveryFileAndPlugin) {
  if (!fs::exists(security_plugin_dir() / "libdds_security_auth.so")) {
    GTEST_SKIP() << "Cyclone's security plugins are not installed in " << security_plugin_dir();
  }
  const std::string xml = security_config_xml(dir_);
  for (const auto& n : security_file_names()) {
    EXPECT_NE(xml.find("file:" + (dir_ / n).string()), std::string::npos) << n;
  }
  for (const char* lib :
       {"libdds_security_auth.so", "libdds_security_ac.so", "libdds_security_crypto.so"}) {
    EXPECT_NE(xml.find((security_plugin_dir() / lib).string()), std::string::npos) << lib;
  }
  EXPECT_EQ(xml.rfind("<CycloneDDS><Domain Id=\"any\"><Security>", 0), 0u);
}

TEST_F(SecurityConfig, MissingFileIsNamed) {
  fs::remove(dir_ / "permissions.p7s");
  try {
    security_config_xml(dir_);
    FAIL() << "no error for a missing permissions.p7s";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("permissions.p7s is missing"), std::string::npos)
        << e.what();
  }
}

TEST_F(SecurityConfig, MissingFolderIsNamed) {
  EXPECT_THROW(security_config_xml(dir_ / "nope"), std::runtime_error);
}

}  // namespace
}  // namespace hvss::transport
