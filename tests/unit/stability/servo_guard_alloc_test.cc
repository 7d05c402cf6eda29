// The servo tick with the watchdog and the passivity guard on must not allocate either
// (docs/ARCHITECTURE.md). Separate executable: it links tests/support/counting_new.cc, which counts
// every allocation.
#include "client/device/simulated_phantom.h"
#include "client/servo/servo_loop.h"

#include "tests/support/counting_new.h"

#include <gtest/gtest.h>

namespace {

TEST(ServoGuardTick, DoesNotAllocate) {
  hvss::device::SimulatedPhantom sim({}, [](double t) { return Eigen::Vector3d(0, -0.03 * t, 0); });
  hvss::servo::ServoConfig config;
  config.watchdog_enabled = true;
  config.passivity_enabled = true;
  hvss::servo::ServoLoop loop(sim, config);
  const long before = hvss::testing::allocation_count();
  for (int k = 0; k < 3000; ++k) {
    if (k % 2 == 0 && (k < 1200 || k > 1600)) {  // a gap: the watchdog fades and ramps back
      hvss::servo::Feedback fb;
      fb.seq = static_cast<std::uint64_t>(k + 1);
      fb.model = hvss::render::plane_model({0, -0.02, 0}, {0, 1, 0}, 1500);
      loop.feedback_input().publish(fb);
    }
    loop.tick(k * 1'000'000LL);
  }
  EXPECT_EQ(hvss::testing::allocation_count() - before, 0);
  EXPECT_GT(loop.peak_device_force(), 0.1);
  EXPECT_EQ(loop.watchdog().timeouts(), 1u);
}

}  // namespace
