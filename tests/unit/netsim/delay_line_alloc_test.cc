// push() and pop_ready() never allocate (the delay line sits in the servo and network paths).
// Separate executable: it replaces the global operator new to count every allocation.
#include "common/netsim/delay_line.h"

#include <gtest/gtest.h>

#include <array>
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

TEST(DelayLine, PushAndPopDoNotAllocate) {
  using namespace hvss::netsim;
  DelayLineConfig c;
  c.delay_s = 0.02;
  c.jitter = {Jitter::lognormal, 0.005, 0.01};
  c.loss.model = Loss::gilbert_elliott;
  c.loss.p_good_to_bad = 0.05;
  c.loss.p_bad_to_good = 0.3;
  c.order = Order::allow_reorder;
  c.capacity = 64;
  c.max_message_bytes = 32;
  DelayLine line(c);
  std::array<std::byte, 32> msg{};
  const long before = allocations.load();
  std::size_t got = 0;
  for (std::int64_t k = 0; k < 20'000; ++k) {
    const std::int64_t now = k * 1'000'000;
    line.push(now, msg);
    while (line.pop_ready(now)) ++got;
  }
  EXPECT_EQ(allocations.load() - before, 0);
  EXPECT_GT(got, 10'000u);
  EXPECT_GT(line.stats().lost, 0u);
}

}  // namespace
