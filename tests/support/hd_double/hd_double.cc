// The HD double's fake device and scheduler. The HD API is a C API over one process-wide device
// and scheduler; the double keeps that state in one object behind a mutex, as the SDK does behind
// its calls.
#include "tests/support/hd_double/hd_double_control.h"

#include <HD/hd.h>

#include <time.h>

#include <atomic>
#include <map>
#include <mutex>
#include <thread>

namespace hvss::testing::hd {
namespace {

constexpr long kPeriodNs = 1'000'000;  // the scheduler's 1 kHz

struct Callback {
  HDSchedulerCallback function;
  void* data;
};

struct Fake {
  std::mutex mutex;
  std::array<double, 3> position{}, velocity{}, pending_force{}, latched_force{};
  int buttons = 0;
  unsigned init_error = 0;
  HDErrorCode error = HD_SUCCESS;  // reported (and cleared) by the next hdGetError
  Counters counters;
  std::map<HDSchedulerHandle, Callback> callbacks;
  HDSchedulerHandle next_handle = 1;
  std::thread scheduler;
  std::atomic<bool> stop{false};
};

Fake& fake() {
  static Fake f;
  return f;
}

thread_local bool on_scheduler_thread = false;
thread_local bool in_frame = false;

// Called with the mutex held: a state call where the SDK allows none.
void check_state_call() {
  Counters& c = fake().counters;
  if (!in_frame) ++c.calls_outside_frame;
  if (!on_scheduler_thread) ++c.calls_off_scheduler;
}

bool is_state(HDenum p) {
  return p == HD_CURRENT_POSITION || p == HD_CURRENT_VELOCITY || p == HD_CURRENT_BUTTONS ||
         p == HD_CURRENT_FORCE;
}

void scheduler_loop() {
  on_scheduler_thread = true;
  Fake& f = fake();
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  while (!f.stop.load()) {
    next.tv_nsec += kPeriodNs;
    if (next.tv_nsec >= 1'000'000'000) {
      next.tv_nsec -= 1'000'000'000;
      ++next.tv_sec;
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
    std::map<HDSchedulerHandle, Callback> now;
    {
      std::lock_guard lock(f.mutex);
      now = f.callbacks;
      ++f.counters.scheduler_ticks;
    }
    for (const auto& [handle, cb] : now) {
      if (cb.function(cb.data) == HD_CALLBACK_DONE) {
        std::lock_guard lock(f.mutex);
        f.callbacks.erase(handle);
        f.counters.scheduled_callbacks = static_cast<int>(f.callbacks.size());
      }
    }
  }
}

}  // namespace

void reset() {
  Fake& f = fake();
  std::lock_guard lock(f.mutex);
  f.position = f.velocity = f.pending_force = f.latched_force = {};
  f.buttons = 0;
  f.init_error = 0;
  f.error = HD_SUCCESS;
  f.counters = {};
  f.callbacks.clear();
}

void set_pose(const std::array<double, 3>& position_mm,
              const std::array<double, 3>& velocity_mm_s) {
  std::lock_guard lock(fake().mutex);
  fake().position = position_mm;
  fake().velocity = velocity_mm_s;
}

void set_buttons(int buttons) {
  std::lock_guard lock(fake().mutex);
  fake().buttons = buttons;
}

void fail_next_init(unsigned error_code) {
  std::lock_guard lock(fake().mutex);
  fake().init_error = error_code;
}

std::array<double, 3> last_force() {
  std::lock_guard lock(fake().mutex);
  return fake().latched_force;
}

Counters counters() {
  std::lock_guard lock(fake().mutex);
  return fake().counters;
}

}  // namespace hvss::testing::hd

using hvss::testing::hd::fake;

extern "C" {

HHD hdInitDevice(HDstring) {
  std::lock_guard lock(fake().mutex);
  if (fake().init_error != 0) {
    fake().error = fake().init_error;
    fake().init_error = 0;
    return HD_INVALID_HANDLE;
  }
  fake().counters.device_enabled = true;
  return 1;
}

void hdMakeCurrentDevice(HHD) {}

void hdDisableDevice(HHD) {
  std::lock_guard lock(fake().mutex);
  fake().counters.device_enabled = false;
  fake().counters.force_output = false;
}

void hdEnable(HDenum cap) {
  std::lock_guard lock(fake().mutex);
  if (cap == HD_FORCE_OUTPUT) fake().counters.force_output = true;
}

HDErrorInfo hdGetError(void) {
  std::lock_guard lock(fake().mutex);
  HDErrorInfo e{fake().error, 0, 1};
  fake().error = HD_SUCCESS;
  return e;
}

HDstring hdGetErrorString(HDErrorCode code) {
  return code == HD_SUCCESS ? "no error" : "HD double: simulated device error";
}

void hdBeginFrame(HHD) {
  std::lock_guard lock(fake().mutex);
  if (!hvss::testing::hd::on_scheduler_thread) ++fake().counters.calls_off_scheduler;
  hvss::testing::hd::in_frame = true;
}

void hdEndFrame(HHD) {
  std::lock_guard lock(fake().mutex);
  if (!hvss::testing::hd::on_scheduler_thread) ++fake().counters.calls_off_scheduler;
  if (!hvss::testing::hd::in_frame) ++fake().counters.calls_outside_frame;
  hvss::testing::hd::in_frame = false;
  fake().latched_force = fake().pending_force;
  ++fake().counters.frames;
}

void hdGetDoublev(HDenum pname, HDdouble* params) {
  std::lock_guard lock(fake().mutex);
  if (hvss::testing::hd::is_state(pname)) hvss::testing::hd::check_state_call();
  switch (pname) {
    case HD_CURRENT_POSITION:
      for (int i = 0; i < 3; ++i) params[i] = fake().position[i];
      return;
    case HD_CURRENT_VELOCITY:
      for (int i = 0; i < 3; ++i) params[i] = fake().velocity[i];
      return;
    case HD_NOMINAL_MAX_FORCE:
      params[0] = 3.3;  // a PHANToM Omni's figure: the back-end must take the device's value
      return;
    case HD_NOMINAL_MAX_CONTINUOUS_FORCE:
      params[0] = 0.88;
      return;
    case HD_USABLE_WORKSPACE_DIMENSIONS: {
      const double box[6] = {-80, -60, -35, 80, 60, 35};
      for (int i = 0; i < 6; ++i) params[i] = box[i];
      return;
    }
    default:
      fake().error = 0x0100;  // HD_INVALID_ENUM in spirit
  }
}

void hdGetIntegerv(HDenum pname, HDint* params) {
  std::lock_guard lock(fake().mutex);
  if (hvss::testing::hd::is_state(pname)) hvss::testing::hd::check_state_call();
  if (pname == HD_CURRENT_BUTTONS) params[0] = fake().buttons;
}

void hdSetDoublev(HDenum pname, const HDdouble* params) {
  std::lock_guard lock(fake().mutex);
  if (hvss::testing::hd::is_state(pname)) hvss::testing::hd::check_state_call();
  if (pname == HD_CURRENT_FORCE) fake().pending_force = {params[0], params[1], params[2]};
}

HDSchedulerHandle hdScheduleAsynchronous(HDSchedulerCallback callback, void* data, HDushort) {
  std::lock_guard lock(fake().mutex);
  const HDSchedulerHandle h = fake().next_handle++;
  fake().callbacks[h] = {callback, data};
  fake().counters.scheduled_callbacks = static_cast<int>(fake().callbacks.size());
  return h;
}

void hdUnschedule(HDSchedulerHandle handle) {
  std::lock_guard lock(fake().mutex);
  fake().callbacks.erase(handle);
  fake().counters.scheduled_callbacks = static_cast<int>(fake().callbacks.size());
}

void hdStartScheduler(void) {
  auto& f = fake();
  if (f.scheduler.joinable()) return;
  f.stop.store(false);
  {
    std::lock_guard lock(f.mutex);
    f.counters.scheduler_running = true;
  }
  f.scheduler = std::thread(hvss::testing::hd::scheduler_loop);
}

void hdStopScheduler(void) {
  auto& f = fake();
  if (!f.scheduler.joinable()) return;
  f.stop.store(true);
  f.scheduler.join();
  std::lock_guard lock(f.mutex);
  f.counters.scheduler_running = false;
}

}  // extern "C"
