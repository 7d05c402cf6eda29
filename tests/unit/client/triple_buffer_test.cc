#include "common/concurrency/triple_buffer.h"

#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <string>
#include <thread>

namespace {

using hvss::concurrency::TripleBuffer;

TEST(TripleBuffer, StartsWithTheInitialValueAndNothingNew) {
  TripleBuffer<int> buffer(7);
  EXPECT_EQ(buffer.latest(), 7);
  EXPECT_FALSE(buffer.take());
  EXPECT_EQ(buffer.latest(), 7);
}

TEST(TripleBuffer, ReaderGetsTheNewestValueOnce) {
  TripleBuffer<int> buffer;
  buffer.publish(1);
  buffer.publish(2);
  buffer.publish(3);
  EXPECT_TRUE(buffer.take());
  EXPECT_EQ(buffer.latest(), 3);  // 1 and 2 were overwritten: latest-value semantics
  EXPECT_FALSE(buffer.take());
  EXPECT_EQ(buffer.latest(), 3);
  buffer.publish(4);
  EXPECT_EQ(buffer.take_latest(), 4);
}

// In place: the writer fills back() and publishes it (any T, here one that allocates); read() is
// null until the first publish, then the newest value, unchanged while nothing new comes.
TEST(TripleBuffer, InPlaceFillAndReadSeeTheNewestOnly) {
  TripleBuffer<std::string> slot;
  EXPECT_EQ(slot.read(), nullptr);
  slot.back() = "one";
  slot.publish();
  slot.back() = "two";
  slot.publish();
  ASSERT_NE(slot.read(), nullptr);
  EXPECT_EQ(*slot.read(), "two");
  slot.back() = "three";
  slot.publish();
  EXPECT_EQ(*slot.read(), "three");
  EXPECT_EQ(*slot.read(), "three");  // nothing new: same value
  TripleBuffer<int> with_initial(5);
  ASSERT_NE(with_initial.read(), nullptr);
  EXPECT_EQ(*with_initial.read(), 5);
}

TEST(TripleBuffer, InterleavedPublishAndTakeNeverLoseTheNewest) {
  TripleBuffer<int> buffer;
  for (int i = 1; i < 100; ++i) {
    buffer.publish(i);
    if (i % 3 == 0) {
      ASSERT_TRUE(buffer.take());
      ASSERT_EQ(buffer.latest(), i);
    }
  }
}

// A value far larger than a word: if the reader ever saw a slot the writer was filling, fields
// written with the same number would differ.
struct Wide {
  std::array<std::uint64_t, 32> field{};
};

TEST(TripleBuffer, TwoThreadStressNeverTearsAndNeverGoesBack) {
  TripleBuffer<Wide> buffer;
  constexpr std::uint64_t kValues = 1'000'000;
  std::atomic<bool> done{false};
  std::thread writer([&] {
    Wide w;
    for (std::uint64_t i = 1; i <= kValues; ++i) {
      w.field.fill(i);
      buffer.publish(w);
    }
    done.store(true);
  });

  std::uint64_t last = 0, torn = 0, backwards = 0, taken = 0;
  auto check = [&] {
    ++taken;
    const Wide& w = buffer.latest();
    for (auto v : w.field) torn += v != w.field[0];
    backwards += w.field[0] < last;
    last = w.field[0];
  };
  while (true) {
    // done is stored after the last publish, so once it is seen one more take() finds the final
    // value if it has not been taken yet.
    const bool finished = done.load();
    if (buffer.take()) check();
    if (finished) {
      if (buffer.take()) check();
      break;
    }
  }
  writer.join();
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(backwards, 0u);
  EXPECT_EQ(last, kValues);  // the final value always arrives
  EXPECT_GT(taken, 1u);
}

}  // namespace
