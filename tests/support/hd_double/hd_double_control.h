#pragma once
// The test's side of the HD double (HD/hd.h): the device's pose and buttons, what the program
// did with it, and every HD state call made where the SDK does not allow it (outside a frame, or
// off the scheduler thread).

#include <array>
#include <cstdint>

namespace hvss::testing::hd {

struct Counters {
  std::uint64_t frames = 0;               // hdBeginFrame ... hdEndFrame pairs completed
  std::uint64_t scheduler_ticks = 0;      // periods the scheduler thread ran
  std::uint64_t calls_outside_frame = 0;  // HD_CURRENT_* get/set outside hdBeginFrame/EndFrame
  std::uint64_t calls_off_scheduler = 0;  // frame or HD_CURRENT_* calls off the scheduler thread
  int scheduled_callbacks = 0;            // asynchronous callbacks currently scheduled
  bool scheduler_running = false;
  bool device_enabled = false;  // hdInitDevice .. hdDisableDevice
  bool force_output = false;    // hdEnable(HD_FORCE_OUTPUT)
};

// Back to a fresh device (no scheduler may be running).
void reset();
// The device's pose in HD units: mm, mm/s.
void set_pose(const std::array<double, 3>& position_mm, const std::array<double, 3>& velocity_mm_s);
void set_buttons(int buttons);
// The next hdInitDevice fails with this error code (0: succeeds).
void fail_next_init(unsigned error_code);
// The force latched by the last hdEndFrame, N.
std::array<double, 3> last_force();
Counters counters();

}  // namespace hvss::testing::hd
