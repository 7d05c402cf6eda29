#pragma once
// PHANToM back-end through the OpenHaptics HD API, in the SDK's documented servo pattern: one
// asynchronous callback at HD_MAX_SCHEDULER_PRIORITY (hdScheduleAsynchronous) runs on the HD
// scheduler's own 1 kHz servo thread, opens a frame (hdBeginFrame), runs hvss's servo tick (whose
// read() and write() make the HD state calls, valid only there) and closes the frame
// (hdEndFrame), which latches the force. The device is its own clock (DeviceClock): servo::run
// hands it the tick instead of sleeping, and the scheduler thread's priority is the SDK's.
//
// Compiled against the SDK with HVSS_WITH_OPENHAPTICS (HD/hd.h and libHD found), else, for the
// tests only, against tests/support/hd_double/ (a fake HD with exactly the calls used here and a
// scheduler thread calling the callback at 1 kHz). The HD headers stay in the .cc (pimpl), so this
// header compiles everywhere.
//
// Units: HD reports positions in mm and velocities in mm/s and takes forces in N; this back-end
// converts to SI.
//
// NOT TESTED on hardware or against the real SDK (neither is on the build machines): the HD
// call sequence is checked on the double only (tests/unit/client/openhaptics_device_test.cc).
// Untested: the SDK's own behaviour (calibration, hdGetError codes on a real fault, the
// scheduler's actual timing and thread priority, force latching), device frames (mm, axes) on a
// real PHANToM, and the HD_NOMINAL_* and workspace values the SDK reports.

#include "client/device/haptic_device.h"

#include <memory>
#include <string>

namespace hvss::device {

class OpenHapticsDevice final : public HapticDevice, public DeviceClock {
 public:
  // Opens the named HD device ("" = HD_DEFAULT_DEVICE), enables force output, schedules the
  // servo callback and starts the HD scheduler (until start_ticks() it renders zero force).
  // Throws std::runtime_error with the HD error text on failure.
  explicit OpenHapticsDevice(const std::string& device_name);
  ~OpenHapticsDevice() override;
  OpenHapticsDevice(const OpenHapticsDevice&) = delete;
  OpenHapticsDevice& operator=(const OpenHapticsDevice&) = delete;

  // Inside the servo callback only (the tick servo::run hands to start_ticks()).
  DeviceState read() noexcept override;
  void write(const Eigen::Vector3d& force) noexcept override;
  DeviceLimits limits() const override;
  std::string_view name() const override { return "openhaptics"; }
  DeviceClock* own_clock() noexcept override { return this; }

  void start_ticks(Tick tick, void* context) override;
  void stop_ticks() override;
  double period_s() const override { return 1e-3; }  // the HD scheduler's default rate, 1 kHz

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hvss::device
