// client/device/openhaptics_device.cc compiled against the HD double (tests/support/hd_double/):
// the back-end opens the device, runs hvss's servo tick inside the HD scheduler's servo callback
// (every HD state call inside a frame, on the scheduler thread), converts units, renders zero
// force when no tick runs, and closes everything. What the double cannot say (the real SDK and a
// real PHANToM) is listed in openhaptics_device.h.

#include "client/device/openhaptics_device.h"
#include "client/render/local_contact_model.h"
#include "client/servo/servo_loop.h"
#include "tests/support/hd_double/hd_double_control.h"

#include <gtest/gtest.h>

#include <sched.h>

#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>

namespace {

namespace hd = hvss::testing::hd;
using hvss::device::OpenHapticsDevice;
using namespace std::chrono_literals;

class OpenHaptics : public ::testing::Test {
 protected:
  void SetUp() override { hd::reset(); }
};

TEST_F(OpenHaptics, OpensWithTheDevicesLimitsAndRendersZeroUntilTicksStart) {
  {
    OpenHapticsDevice device("");
    const auto limits = device.limits();
    EXPECT_DOUBLE_EQ(limits.max_force, 3.3);  // the device's figure, not the Desktop's default
    EXPECT_DOUBLE_EQ(limits.continuous_force, 0.88);
    EXPECT_NEAR(limits.workspace.min().x(), -0.080, 1e-12);  // mm -> m
    EXPECT_NEAR(limits.workspace.max().z(), 0.035, 1e-12);
    EXPECT_EQ(device.own_clock(), &device);
    std::this_thread::sleep_for(30ms);
    const auto c = hd::counters();
    EXPECT_TRUE(c.device_enabled);
    EXPECT_TRUE(c.force_output);
    EXPECT_TRUE(c.scheduler_running);
    EXPECT_EQ(c.scheduled_callbacks, 1);
    EXPECT_GT(c.frames, 5u);  // the callback runs frames from the start, with zero force
    EXPECT_EQ(hd::last_force(), (std::array<double, 3>{0, 0, 0}));
    EXPECT_EQ(c.calls_outside_frame, 0u);
    EXPECT_EQ(c.calls_off_scheduler, 0u);
  }
  const auto c = hd::counters();
  EXPECT_FALSE(c.scheduler_running);
  EXPECT_EQ(c.scheduled_callbacks, 0);
  EXPECT_FALSE(c.device_enabled);
}

TEST_F(OpenHaptics, ServoTickRunsInsideTheSchedulerCallback) {
  OpenHapticsDevice device("");
  // 5 mm into a floor at y = -20 mm (device frame), held still.
  hd::set_pose({0, -25, 0}, {0, 0, 0});
  hd::set_buttons(1);
  hvss::servo::ServoLoop loop(device, {});
  hvss::servo::Feedback fb;
  fb.seq = 1;
  fb.model = hvss::render::plane_model({0, -0.020, 0}, {0, 1, 0}, 1500.0);
  loop.feedback_input().publish(fb);

  hvss::concurrency::SpscRing<hvss::servo::TraceRow> rows(256);
  hvss::servo::RunOptions options;
  options.duration_s = 0.2;
  options.trace = &rows;
  const auto before = hd::counters().frames;
  const auto stats = hvss::servo::run(loop, options);
  const auto c = hd::counters();
  EXPECT_TRUE(stats.device_clock);
  EXPECT_EQ(stats.ticks, 200u);
  EXPECT_GE(c.frames - before, 200u);
  EXPECT_EQ(c.calls_outside_frame, 0u) << "HD state read or set outside hdBeginFrame/hdEndFrame";
  EXPECT_EQ(c.calls_off_scheduler, 0u) << "HD state call off the HD scheduler thread";
  EXPECT_EQ(stats.tick_thread_policy, SCHED_OTHER);  // the double's scheduler thread is normal
  // The floor pushed back along +y, through the whole pipeline (map, safety) to the device.
  hvss::servo::TraceRow row, last;
  int n = 0;
  while (rows.try_pop(row)) {
    last = row;
    ++n;
  }
  ASSERT_GT(n, 100);
  EXPECT_GT(last.device[1], 0.05);
  EXPECT_NEAR(last.device[0], 0.0, 1e-9);
  EXPECT_NEAR(last.device[2], 0.0, 1e-9);
  EXPECT_NEAR(last.position[1], -0.025, 1e-12);
  EXPECT_GT(stats.peak_device_force_n, 0.05);
  // Ticks stopped with the run: the next frames render zero force.
  std::this_thread::sleep_for(20ms);
  EXPECT_EQ(hd::last_force(), (std::array<double, 3>{0, 0, 0}));
  EXPECT_EQ(loop.ticks(), 200u);
}

TEST_F(OpenHaptics, ReadConvertsMillimetresToMetres) {
  OpenHapticsDevice device("");
  hd::set_pose({10, -20, 30}, {100, 0, -50});
  hd::set_buttons(2);
  struct Seen {
    OpenHapticsDevice* device;
    hvss::device::DeviceState state;
    std::atomic<bool> done{false};
  } seen{&device, {}};
  device.start_ticks(
      [](void* context) noexcept {
        auto& s = *static_cast<Seen*>(context);
        if (s.done.load()) return;
        s.state = s.device->read();
        s.device->write(Eigen::Vector3d(0.5, 0, 0));
        s.done.store(true);
      },
      &seen);
  const auto until = std::chrono::steady_clock::now() + 2s;
  while (!seen.done.load() && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(1ms);
  device.stop_ticks();
  ASSERT_TRUE(seen.done.load());
  EXPECT_TRUE(seen.state.position.isApprox(Eigen::Vector3d(0.010, -0.020, 0.030)));
  EXPECT_TRUE(seen.state.velocity.isApprox(Eigen::Vector3d(0.1, 0, -0.05)));
  EXPECT_EQ(seen.state.buttons, 2u);
  EXPECT_FALSE(seen.state.fault);
}

TEST_F(OpenHaptics, AnInitErrorIsAClearException) {
  hd::fail_next_init(0x0301);
  try {
    OpenHapticsDevice device("PHANToM 2");
    FAIL() << "opened";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open device"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(hd::counters().scheduler_running);
}

}  // namespace
