#include "client/device/make_device.h"

#include <gtest/gtest.h>

namespace {

using hvss::device::make_device;

TEST(MakeDevice, SimAndErrors) {
  hvss::device::DeviceOptions options;
  auto sim = make_device("sim", options);
  EXPECT_EQ(sim->name(), "sim");
  EXPECT_NEAR(sim->limits().max_force, 7.9, 1e-12);
  EXPECT_THROW(make_device("falcon", options), std::invalid_argument);
  EXPECT_THROW(make_device("replay", options), std::runtime_error);  // no file named
}

TEST(MakeDevice, OpenHapticsSaysHowToBuildIt) {
  if (hvss::device::openhaptics_available()) GTEST_SKIP() << "built with OpenHaptics";
  try {
    make_device("openhaptics", {});
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("built without OpenHaptics"), std::string::npos) << what;
    EXPECT_NE(what.find("HD/hd.h"), std::string::npos) << what;
    EXPECT_NE(what.find("-DHVSS_WITH_OPENHAPTICS=ON"), std::string::npos) << what;
  }
}

}  // namespace
