// The servo tick must not allocate (DESIGN.md). This executable replaces the global operator new
// with a counting one (the only way to see every allocation, including the standard library's)
// and runs ticks through both force paths, model fades, a fault and the trace ring.
#include "client/device/simulated_phantom.h"
#include "client/servo/servo_loop.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
// Process-wide by necessity: operator new has no context to hang a counter on.
std::atomic<long> allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace {

TEST(ServoTick, DoesNotAllocate) {
  hvss::device::SimulatedPhantom sim({}, [](double t) { return Eigen::Vector3d(0, -0.03 * t, 0); });
  hvss::servo::ServoLoop loop(sim, {});
  hvss::concurrency::SpscRing<hvss::servo::TraceRow> ring(16);
  hvss::servo::TraceRow row;

  const long before = allocations.load();
  for (int k = 0; k < 3000; ++k) {
    if (k % 2 == 0) {  // a 500 Hz "server": a new packet every other tick
      hvss::servo::Feedback fb;
      fb.seq = static_cast<std::uint64_t>(k + 1);
      if (k < 1000)
        fb.model = hvss::render::plane_model({0, -0.02, 0}, {0, 1, 0}, 1500);
      else if (k < 2000)
        fb.force = {0, 5.0 + k % 7, 0};  // response-force path
      else if (k == 2500)
        fb.force = {0, NAN, 0};  // fault path
      loop.feedback_input().publish(fb);
    }
    const auto& r = loop.tick(k * 1'000'000LL);
    if (!ring.try_push(r)) ring.try_pop(row);
  }
  EXPECT_EQ(allocations.load() - before, 0);
  EXPECT_GT(loop.peak_device_force(), 0.5);
}

}  // namespace
