#include "client/device/make_device.h"

#include "client/device/replay_device.h"

#if HVSS_WITH_OPENHAPTICS
#include "client/device/openhaptics_device.h"
#endif

#include <stdexcept>

namespace hvss::device {

const std::vector<std::string>& device_names() {
  static const std::vector<std::string> names{"sim", "replay", "openhaptics"};
  return names;
}

bool openhaptics_available() noexcept { return HVSS_WITH_OPENHAPTICS != 0; }

std::unique_ptr<HapticDevice> make_device(std::string_view name, const DeviceOptions& options) {
  if (name == "sim") {
    auto config = options.sim;
    config.servo_period = options.servo_period;
    return std::make_unique<SimulatedPhantom>(config, options.target);
  }
  if (name == "replay") {
    if (options.replay_file.empty())
      throw std::runtime_error("device 'replay' needs a trace file (--replay-file)");
    return std::make_unique<ReplayDevice>(load_replay_trace(options.replay_file),
                                          options.servo_period);
  }
  if (name == "openhaptics") {
#if HVSS_WITH_OPENHAPTICS
    return std::make_unique<OpenHapticsDevice>(options.openhaptics_device);
#else
    throw std::runtime_error(
        "device 'openhaptics': built without OpenHaptics (HD/hd.h not found; configure with "
        "-DHVSS_WITH_OPENHAPTICS=ON on a machine with the SDK)");
#endif
  }
  throw std::invalid_argument("unknown device '" + std::string(name) +
                              "' (known: sim, replay, openhaptics)");
}

}  // namespace hvss::device
