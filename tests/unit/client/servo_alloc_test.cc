// The servo tick must not allocate (docs/ARCHITECTURE.md). This executable links
// tests/support/counting_new.cc (a counting global operator new) and runs ticks through both force
// paths, model fades, a fault and the trace ring.
#include "client/device/simulated_phantom.h"
#include "client/servo/servo_loop.h"

#include "tests/support/counting_new.h"

#include <gtest/gtest.h>

namespace {

TEST(ServoTick, DoesNotAllocate) {
  hvss::device::SimulatedPhantom sim({}, [](double t) { return Eigen::Vector3d(0, -0.03 * t, 0); });
  hvss::servo::ServoLoop loop(sim, {});
  hvss::concurrency::SpscRing<hvss::servo::TraceRow> ring(16);
  hvss::servo::TraceRow row;

  const long before = hvss::testing::allocation_count();
  for (int k = 0; k < 3000; ++k) {
    if (k % 2 == 0) {  // a 500 Hz "server": a new packet every other tick
      hvss::servo::Feedback fb;
      fb.seq = static_cast<std::uint64_t>(k + 1);
      if (k < 1000)
        fb.model = hvss::render::plane_model({0, -0.02, 0}, {0, 1, 0}, 1500);
      else if (k < 2000)
        fb.force = {0, 5.0 + k % 7, 0};  // response-force path
      else if (k == 2500)
        fb.force = {0, NAN, 0};  // fault path
      loop.feedback_input().publish(fb);
    }
    const auto& r = loop.tick(k * 1'000'000LL);
    if (!ring.try_push(r)) ring.try_pop(row);
  }
  EXPECT_EQ(hvss::testing::allocation_count() - before, 0);
  EXPECT_GT(loop.peak_device_force(), 0.5);
}

}  // namespace
