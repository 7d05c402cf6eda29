// The servo tick with the watchdog and the passivity guard on must not allocate either (DESIGN.md).
// Separate executable: it replaces the global operator new to count allocations.
#include "client/device/simulated_phantom.h"
#include "client/servo/servo_loop.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<long> allocations{0};  // process-wide by necessity: operator new has no context
}  // namespace

void* operator new(std::size_t size) {
  allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace {

TEST(ServoGuardTick, DoesNotAllocate) {
  hvss::device::SimulatedPhantom sim({}, [](double t) { return Eigen::Vector3d(0, -0.03 * t, 0); });
  hvss::servo::ServoConfig config;
  config.watchdog_enabled = true;
  config.passivity_enabled = true;
  hvss::servo::ServoLoop loop(sim, config);
  const long before = allocations.load();
  for (int k = 0; k < 3000; ++k) {
    if (k % 2 == 0 && (k < 1200 || k > 1600)) {  // a gap: the watchdog fades and ramps back
      hvss::servo::Feedback fb;
      fb.seq = static_cast<std::uint64_t>(k + 1);
      fb.model = hvss::render::plane_model({0, -0.02, 0}, {0, 1, 0}, 1500);
      loop.feedback_input().publish(fb);
    }
    loop.tick(k * 1'000'000LL);
  }
  EXPECT_EQ(allocations.load() - before, 0);
  EXPECT_GT(loop.peak_device_force(), 0.1);
  EXPECT_EQ(loop.watchdog().timeouts(), 1u);
}

}  // namespace
