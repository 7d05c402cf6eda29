// The server's seat bookkeeping (server/session/seat_table.h) on made-up stamps: a seat's tool is
// present exactly while its newest command is younger than the lease; joins, leaves and driver
// changes are counted once each.
#include "server/session/seat_table.h"

#include <gtest/gtest.h>

namespace {

using hvss::session::SeatCommand;
using hvss::session::SeatEvent;
using hvss::session::SeatTable;

constexpr int64_t kMs = 1'000'000;

SeatCommand command(int64_t received_ms, uint64_t client, uint64_t seq) {
  SeatCommand c;
  c.receive_ns = received_ms * kMs;
  c.client_id = client;
  c.seq = seq;
  c.position = {0.01, 0.02, 0.03};
  return c;
}

TEST(SeatTable, PresentExactlyWithinTheLease) {
  SeatTable t(2, 250 * kMs);
  EXPECT_EQ(t.update(0, nullptr, 0), SeatEvent::kNone);  // never a command: absent
  EXPECT_FALSE(t.seat(0).present);

  const SeatCommand c = command(1000, 7, 1);
  EXPECT_EQ(t.update(0, &c, 1000 * kMs), SeatEvent::kJoined);
  EXPECT_TRUE(t.seat(0).present);
  EXPECT_EQ(t.seat(0).command.position, c.position);
  // The same command, re-read while it is still fresh: present, no event.
  EXPECT_EQ(t.update(0, &c, 1249 * kMs), SeatEvent::kNone);
  EXPECT_TRUE(t.seat(0).present);
  // One lease after it arrived: gone.
  EXPECT_EQ(t.update(0, &c, 1250 * kMs), SeatEvent::kLeft);
  EXPECT_FALSE(t.seat(0).present);
  EXPECT_EQ(t.update(0, &c, 1300 * kMs), SeatEvent::kNone);
  // A new command brings the seat back.
  const SeatCommand d = command(1400, 7, 2);
  EXPECT_EQ(t.update(0, &d, 1401 * kMs), SeatEvent::kJoined);
  EXPECT_EQ(t.seat(0).joins, 2u);
  EXPECT_EQ(t.seat(0).leaves, 1u);
  EXPECT_EQ(t.present_count(), 1);
  EXPECT_FALSE(t.seat(1).present);  // the other seat never had a command
}

TEST(SeatTable, ADifferentClientOnAPresentSeatIsADriverChange) {
  SeatTable t(1, 250 * kMs);
  const SeatCommand trainee = command(0, 1, 10), instructor = command(5, 2, 1);
  t.update(0, &trainee, 0);
  EXPECT_EQ(t.update(0, &instructor, 5 * kMs), SeatEvent::kDriverChanged);
  EXPECT_EQ(t.seat(0).command.client_id, 2u);
  const SeatCommand back = command(10, 1, 20);
  EXPECT_EQ(t.update(0, &back, 10 * kMs), SeatEvent::kDriverChanged);
  EXPECT_EQ(t.seat(0).driver_changes, 2u);
  EXPECT_EQ(t.seat(0).joins, 1u);
}

TEST(SeatTable, RejectsBadSizes) {
  EXPECT_THROW(SeatTable(0, kMs), std::invalid_argument);
  EXPECT_THROW(SeatTable(1, 0), std::invalid_argument);
  SeatTable t(1, kMs);
  EXPECT_THROW(t.update(1, nullptr, 0), std::out_of_range);
}

}  // namespace
