// push() and pop_ready() never allocate (the delay line sits in the servo and network paths).
// Separate executable: it links tests/support/counting_new.cc, which counts every allocation.
#include "common/netsim/delay_line.h"

#include "tests/support/counting_new.h"

#include <gtest/gtest.h>

#include <array>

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
  const long before = hvss::testing::allocation_count();
  std::size_t got = 0;
  for (std::int64_t k = 0; k < 20'000; ++k) {
    const std::int64_t now = k * 1'000'000;
    line.push(now, msg);
    while (line.pop_ready(now)) ++got;
  }
  EXPECT_EQ(hvss::testing::allocation_count() - before, 0);
  EXPECT_GT(got, 10'000u);
  EXPECT_GT(line.stats().lost, 0u);
}

}  // namespace
