// Compiled only with HVSS_WITH_OPENHAPTICS (see client/CMakeLists.txt). Untested on hardware.
#include "client/device/openhaptics_device.h"

#include <HD/hd.h>

#include <chrono>
#include <stdexcept>
#include <string>

namespace hvss::device {
namespace {

constexpr double kMm = 1e3;

std::string hd_error_text(const HDErrorInfo& e) {
  return std::string(hdGetErrorString(e.errorCode)) + " (HD error " + std::to_string(e.errorCode) +
         ", internal " + std::to_string(e.internalErrorCode) + ")";
}

}  // namespace

struct OpenHapticsDevice::Impl {
  HHD handle = HD_INVALID_HANDLE;
  bool in_frame = false;
  std::chrono::steady_clock::time_point opened = std::chrono::steady_clock::now();
  DeviceLimits limits = phantom_desktop_limits();
};

OpenHapticsDevice::OpenHapticsDevice(const std::string& device_name)
    : impl_(std::make_unique<Impl>()) {
  impl_->handle = hdInitDevice(device_name.empty() ? HD_DEFAULT_DEVICE : device_name.c_str());
  HDErrorInfo error = hdGetError();
  if (HD_DEVICE_ERROR(error))
    throw std::runtime_error("OpenHaptics: cannot open device: " + hd_error_text(error));
  hdMakeCurrentDevice(impl_->handle);
  HDdouble max_force = 0, continuous = 0;
  hdGetDoublev(HD_NOMINAL_MAX_FORCE, &max_force);
  hdGetDoublev(HD_NOMINAL_MAX_CONTINUOUS_FORCE, &continuous);
  if (max_force > 0) impl_->limits.max_force = max_force;
  if (continuous > 0) impl_->limits.continuous_force = continuous;
  HDdouble box[6] = {0, 0, 0, 0, 0, 0};  // minX, minY, minZ, maxX, maxY, maxZ in mm
  hdGetDoublev(HD_USABLE_WORKSPACE_DIMENSIONS, box);
  if (box[3] > box[0])
    impl_->limits.workspace = Eigen::AlignedBox3d(Eigen::Vector3d(box[0], box[1], box[2]) / kMm,
                                                  Eigen::Vector3d(box[3], box[4], box[5]) / kMm);
  hdEnable(HD_FORCE_OUTPUT);
  hdStartScheduler();
  error = hdGetError();
  if (HD_DEVICE_ERROR(error)) {
    hdDisableDevice(impl_->handle);
    throw std::runtime_error("OpenHaptics: cannot start the scheduler: " + hd_error_text(error));
  }
}

OpenHapticsDevice::~OpenHapticsDevice() {
  if (impl_->in_frame) hdEndFrame(impl_->handle);
  hdStopScheduler();
  hdDisableDevice(impl_->handle);
}

DeviceState OpenHapticsDevice::read() noexcept {
  DeviceState s;
  hdBeginFrame(impl_->handle);
  impl_->in_frame = true;
  HDdouble p[3] = {0, 0, 0}, v[3] = {0, 0, 0};
  HDint buttons = 0;
  hdGetDoublev(HD_CURRENT_POSITION, p);
  hdGetDoublev(HD_CURRENT_VELOCITY, v);
  hdGetIntegerv(HD_CURRENT_BUTTONS, &buttons);
  s.position = Eigen::Vector3d(p[0], p[1], p[2]) / kMm;
  s.velocity = Eigen::Vector3d(v[0], v[1], v[2]) / kMm;
  s.buttons = static_cast<std::uint32_t>(buttons);
  s.time = std::chrono::duration<double>(std::chrono::steady_clock::now() - impl_->opened).count();
  s.fault = HD_DEVICE_ERROR(hdGetError());
  return s;
}

void OpenHapticsDevice::write(const Eigen::Vector3d& force) noexcept {
  if (!impl_->in_frame) hdBeginFrame(impl_->handle);
  const HDdouble f[3] = {force.x(), force.y(), force.z()};  // N: HD takes newtons
  hdSetDoublev(HD_CURRENT_FORCE, f);
  hdEndFrame(impl_->handle);
  impl_->in_frame = false;
}

DeviceLimits OpenHapticsDevice::limits() const { return impl_->limits; }

}  // namespace hvss::device
