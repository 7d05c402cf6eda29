#include "common/concurrency/spsc_ring.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <thread>

namespace {

using hvss::concurrency::SpscRing;

TEST(SpscRing, FifoAndFull) {
  SpscRing<int> ring(3);
  EXPECT_TRUE(ring.try_push(1));
  EXPECT_TRUE(ring.try_push(2));
  EXPECT_TRUE(ring.try_push(3));
  EXPECT_FALSE(ring.try_push(4));  // full: the producer is told, never blocked
  int v = 0;
  ASSERT_TRUE(ring.try_pop(v));
  EXPECT_EQ(v, 1);
  EXPECT_TRUE(ring.try_push(4));
  for (int expected : {2, 3, 4}) {
    ASSERT_TRUE(ring.try_pop(v));
    EXPECT_EQ(v, expected);
  }
  EXPECT_FALSE(ring.try_pop(v));
  EXPECT_THROW(SpscRing<int>(0), std::invalid_argument);
}

TEST(SpscRing, TwoThreadStreamArrivesInOrder) {
  SpscRing<std::uint64_t> ring(64);
  constexpr std::uint64_t kCount = 500'000;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kCount;)
      if (ring.try_push(i)) ++i;
  });
  std::uint64_t expected = 0, out = 0, wrong = 0;
  while (expected < kCount)
    if (ring.try_pop(out)) wrong += out != expected++;
  producer.join();
  EXPECT_EQ(wrong, 0u);
}

}  // namespace
