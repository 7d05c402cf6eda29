// The config rule (CYCLONEDDS_URI honoured, else embedded loopback) and that the embedded XML
// is the shipped deploy/cyclonedds/loopback.xml. No DDS entity is created here.
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "common/transport/dds_config.h"

namespace hvss::transport {
namespace {

class DdsConfigTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (const char* v = std::getenv("CYCLONEDDS_URI")) saved_ = v;
  }
  void TearDown() override {
    if (saved_) {
      setenv("CYCLONEDDS_URI", saved_->c_str(), 1);
    } else {
      unsetenv("CYCLONEDDS_URI");
    }
  }
  std::optional<std::string> saved_;
};

TEST_F(DdsConfigTest, EmbeddedLoopbackWhenUnsetOrEmpty) {
  unsetenv("CYCLONEDDS_URI");
  DdsConfig c = resolve_dds_config();
  EXPECT_EQ(c.source, ConfigSource::kEmbeddedLoopback);
  EXPECT_EQ(c.config, loopback_config_xml());
  setenv("CYCLONEDDS_URI", "", 1);
  EXPECT_EQ(resolve_dds_config().source, ConfigSource::kEmbeddedLoopback);
}

TEST_F(DdsConfigTest, EnvironmentIsHonoured) {
  setenv("CYCLONEDDS_URI", "file:///etc/some.xml", 1);
  DdsConfig c = resolve_dds_config({.external_domain_id = 7, .extra_xml = {}});
  EXPECT_EQ(c.source, ConfigSource::kEnvironment);
  EXPECT_EQ(c.config.rfind("file:///etc/some.xml,", 0), 0u) << c.config;
  EXPECT_NE(c.config.find("<ExternalDomainId>7</ExternalDomainId>"), std::string::npos);
}

TEST_F(DdsConfigTest, EmbeddedBindsLoopbackOnly) {
  const std::string_view x = loopback_config_xml();
  EXPECT_NE(x.find("<NetworkInterface name=\"lo\"/>"), std::string::npos);
  EXPECT_NE(x.find("<AllowMulticast>false</AllowMulticast>"), std::string::npos);
  EXPECT_NE(x.find("<ParticipantIndex>auto</ParticipantIndex>"), std::string::npos);
  EXPECT_NE(x.find("<MaxAutoParticipantIndex>30</MaxAutoParticipantIndex>"), std::string::npos);
  EXPECT_NE(x.find("<Peer address=\"127.0.0.1\"/>"), std::string::npos);
  EXPECT_NE(x.find("<Domain Id=\"any\">"), std::string::npos)
      << "a Domain Id other than 'any' would make Cyclone ignore it for other ids (built-in "
         "default)";
  EXPECT_EQ(x.find("eth"), std::string::npos);
}

TEST_F(DdsConfigTest, ShippedFileEqualsEmbedded) {
  std::ifstream in(std::string(HVSS_SOURCE_DIR) + "/deploy/cyclonedds/loopback.xml");
  ASSERT_TRUE(in) << "deploy/cyclonedds/loopback.xml missing";
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), loopback_config_xml());
}

}  // namespace
}  // namespace hvss::transport
