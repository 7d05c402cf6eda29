#pragma once
// Opens a device back-end by name ("sim", "replay", "openhaptics"), for the command line and the
// scene file. Back-ends that were not compiled in are still known by name and fail with an error
// that says how to build them.

#include "client/device/haptic_device.h"
#include "client/device/simulated_phantom.h"

#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace hvss::device {

struct DeviceOptions {
  double servo_period = 1e-3;         // s
  SimulatedPhantomConfig sim;         // "sim" (its servo_period is overridden by the one above)
  TargetPath target;                  // "sim": the simulated hand's path
  std::filesystem::path replay_file;  // "replay": a trace CSV (replay_device.h)
  std::string openhaptics_device;     // "openhaptics": HD device name, empty = default device
};

// Every name make_device() knows, compiled in or not.
const std::vector<std::string>& device_names();
// True when the OpenHaptics back-end was compiled in (HD/hd.h found at configure time).
bool openhaptics_available() noexcept;

// Throws std::invalid_argument for an unknown name, std::runtime_error when the back-end is not
// compiled in or the device cannot be opened.
std::unique_ptr<HapticDevice> make_device(std::string_view name, const DeviceOptions& options);

}  // namespace hvss::device
