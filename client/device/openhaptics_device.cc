// Compiled against the OpenHaptics SDK with HVSS_WITH_OPENHAPTICS, or against
// tests/support/hd_double/ for its unit test (client/CMakeLists.txt). Untested on hardware.
#include "client/device/openhaptics_device.h"

#include <HD/hd.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>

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
  HDSchedulerHandle callback = 0;
  bool scheduled = false;
  std::chrono::steady_clock::time_point opened = std::chrono::steady_clock::now();
  DeviceLimits limits = phantom_desktop_limits();
  // start_ticks() / stop_ticks() against the scheduler thread: the callback raises in_tick
  // BEFORE it loads the tick, and stop_ticks() clears the tick BEFORE it waits for in_tick to
  // fall (both sequentially consistent), so once stop_ticks() returns no tick runs.
  std::atomic<Tick> tick{nullptr};
  std::atomic<void*> context{nullptr};
  std::atomic<bool> in_tick{false};
  bool written = false;  // scheduler thread: the tick set this frame's force
  bool fault = false;    // scheduler thread: the last frame reported an HD error

  static HDCallbackCode HDCALLBACK servo(void* data);
};

// The servo callback, on the HD scheduler thread once per servo period.
HDCallbackCode HDCALLBACK OpenHapticsDevice::Impl::servo(void* data) {
  auto& impl = *static_cast<Impl*>(data);
  hdBeginFrame(impl.handle);
  impl.fault = HD_DEVICE_ERROR(hdGetError());
  impl.written = false;
  impl.in_tick.store(true);
  if (const Tick t = impl.tick.load(); t != nullptr) t(impl.context.load());
  impl.in_tick.store(false);
  if (!impl.written) {
    const HDdouble zero[3] = {0, 0, 0};
    hdSetDoublev(HD_CURRENT_FORCE, zero);
  }
  hdEndFrame(impl.handle);
  if (HD_DEVICE_ERROR(hdGetError())) impl.fault = true;  // seen by the next read()
  return HD_CALLBACK_CONTINUE;
}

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
  impl_->callback = hdScheduleAsynchronous(Impl::servo, impl_.get(), HD_MAX_SCHEDULER_PRIORITY);
  error = hdGetError();
  if (HD_DEVICE_ERROR(error)) {
    hdDisableDevice(impl_->handle);
    throw std::runtime_error("OpenHaptics: cannot schedule the servo callback: " +
                             hd_error_text(error));
  }
  impl_->scheduled = true;
  hdStartScheduler();
  error = hdGetError();
  if (HD_DEVICE_ERROR(error)) {
    hdUnschedule(impl_->callback);
    hdDisableDevice(impl_->handle);
    throw std::runtime_error("OpenHaptics: cannot start the scheduler: " + hd_error_text(error));
  }
}

OpenHapticsDevice::~OpenHapticsDevice() {
  stop_ticks();
  hdStopScheduler();
  if (impl_->scheduled) hdUnschedule(impl_->callback);
  hdDisableDevice(impl_->handle);
}

void OpenHapticsDevice::start_ticks(Tick tick, void* context) {
  impl_->context.store(context);
  impl_->tick.store(tick);
}

void OpenHapticsDevice::stop_ticks() {
  impl_->tick.store(nullptr);
  while (impl_->in_tick.load()) std::this_thread::sleep_for(std::chrono::microseconds(100));
}

DeviceState OpenHapticsDevice::read() noexcept {
  DeviceState s;
  HDdouble p[3] = {0, 0, 0}, v[3] = {0, 0, 0};
  HDint buttons = 0;
  hdGetDoublev(HD_CURRENT_POSITION, p);
  hdGetDoublev(HD_CURRENT_VELOCITY, v);
  hdGetIntegerv(HD_CURRENT_BUTTONS, &buttons);
  s.position = Eigen::Vector3d(p[0], p[1], p[2]) / kMm;
  s.velocity = Eigen::Vector3d(v[0], v[1], v[2]) / kMm;
  s.buttons = static_cast<std::uint32_t>(buttons);
  s.time = std::chrono::duration<double>(std::chrono::steady_clock::now() - impl_->opened).count();
  s.fault = impl_->fault || HD_DEVICE_ERROR(hdGetError());
  return s;
}

void OpenHapticsDevice::write(const Eigen::Vector3d& force) noexcept {
  const HDdouble f[3] = {force.x(), force.y(), force.z()};  // N: HD takes newtons
  hdSetDoublev(HD_CURRENT_FORCE, f);
  impl_->written = true;
}

DeviceLimits OpenHapticsDevice::limits() const { return impl_->limits; }

}  // namespace hvss::device
