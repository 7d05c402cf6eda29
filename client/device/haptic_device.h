#pragma once
// The haptic device as the servo loop sees it. SI units inside (m, m/s, N, s): every back-end
// converts from its own units (the PHANToM's HD API speaks mm and mm/s) so nothing above this
// interface knows what device is attached. Vendor SDK headers never appear here or in any other
// public header: a back-end that needs one keeps it in its .cc.
//
// Per tick the servo loop calls read() once, then write() once. Both are called from the servo
// thread only, must not block for longer than the device needs, must not allocate and must not
// throw (a device fault is reported through DeviceState::fault, and the loop writes zero force).
//
// The servo thread is hvss's own (servo::run sleeps to each deadline) unless the device has a
// clock of its own (own_clock()): then the device's driver thread calls the tick once per device
// period, and read() and write() run inside that call (OpenHaptics: the HD scheduler's servo
// callback, the only place HD state may be read and forces set).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <string_view>

namespace hvss::device {

struct DeviceState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // m, device frame (tool tip)
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // m/s
  std::uint32_t buttons = 0;                           // bit i = button i pressed
  double time = 0;                                     // s since the device was opened
  bool fault = false;  // the device could not be read (stale values); write zero force
};

// What the device can do. The safety stage clamps to max_force; the workspace is where the tool
// can physically go; max_stiffness is the stiffest spring the manufacturer says the device renders
// stably (per axis), for choosing how stiff a local contact model may be.
struct DeviceLimits {
  double max_force = 7.9;          // N, peak (PHANToM Desktop at the nominal position)
  double continuous_force = 1.75;  // N, sustainable for hours (thermal limit)
  Eigen::AlignedBox3d workspace{Eigen::Vector3d(-0.080, -0.060, -0.060),
                                Eigen::Vector3d(0.080, 0.060, 0.060)};  // m, 160 x 120 x 120 mm
  Eigen::Vector3d max_stiffness{1860.0, 2350.0, 1480.0};                // N/m per axis
};

// PHANToM Desktop figures from SensAble's specification sheet (the values docs/PAPER.md quotes):
// 7.9 N peak, 1.75 N continuous, > 160 W x 120 H x 120 D mm, 1.86 / 2.35 / 1.48 N/mm.
inline DeviceLimits phantom_desktop_limits() { return DeviceLimits{}; }

// A device driver thread that runs the servo tick.
class DeviceClock {
 public:
  // Called on the driver's thread once per period; `context` is start_ticks()'s.
  using Tick = void (*)(void* context) noexcept;
  virtual ~DeviceClock() = default;
  // From now on each period runs tick(context), with read() and write() inside it, until
  // stop_ticks(). A period with no tick renders zero force.
  virtual void start_ticks(Tick tick, void* context) = 0;
  // Returns once no tick runs and none will (the context may then go).
  virtual void stop_ticks() = 0;
  virtual double period_s() const = 0;
};

class HapticDevice {
 public:
  virtual ~HapticDevice() = default;

  // Latest device state. Servo thread; noexcept by contract.
  virtual DeviceState read() noexcept = 0;
  // Force on the tool for the next servo period, N, device frame. Servo thread; noexcept.
  virtual void write(const Eigen::Vector3d& force) noexcept = 0;
  virtual DeviceLimits limits() const = 0;
  virtual std::string_view name() const = 0;
  // The device's own servo thread, or nullptr: hvss's timing loop drives read() and write().
  virtual DeviceClock* own_clock() noexcept { return nullptr; }
};

}  // namespace hvss::device
