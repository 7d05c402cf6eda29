#pragma once
// PHANToM back-end through the OpenHaptics HD API. Compiled only when the SDK is found
// (CMake option HVSS_WITH_OPENHAPTICS, HD/hd.h); the HD headers stay in the .cc (pimpl), so this
// header compiles everywhere.
//
// Units: HD reports positions in mm and velocities in mm/s and takes forces in N; this back-end
// converts to SI. Frames: each read() opens an HD frame (hdBeginFrame) and the matching write()
// closes it (hdEndFrame), so one servo tick is one HD frame and the force is latched at its end.
//
// NOT TESTED on hardware (no SDK on the build machines). Known limitation: the HD scheduler runs
// its own 1 kHz servo thread and HD state calls are only valid inside scheduler callbacks; until
// the servo loop can be driven from an hdScheduleAsynchronous callback (next step), this back-end
// runs the device scheduler and calls hdBeginFrame/hdEndFrame from our servo thread, which the SDK
// documents as unsupported on some platforms.

#include "client/device/haptic_device.h"

#include <memory>
#include <string>

namespace hvss::device {

class OpenHapticsDevice final : public HapticDevice {
 public:
  // Opens the named HD device ("" = HD_DEFAULT_DEVICE), enables force output and starts the HD
  // scheduler. Throws std::runtime_error with the HD error text on failure.
  explicit OpenHapticsDevice(const std::string& device_name);
  ~OpenHapticsDevice() override;
  OpenHapticsDevice(const OpenHapticsDevice&) = delete;
  OpenHapticsDevice& operator=(const OpenHapticsDevice&) = delete;

  DeviceState read() noexcept override;
  void write(const Eigen::Vector3d& force) noexcept override;
  DeviceLimits limits() const override;
  std::string_view name() const override { return "openhaptics"; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hvss::device
