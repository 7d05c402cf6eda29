// Real DDS on loopback: one client drives a seat at a time (ToolCommand's exclusive ownership,
// common/transport/topics.h). A stronger writer takes the seat over, and the seat falls back to
// the weaker one when the stronger is deleted or stops writing (its liveliness lease expires).
#include <atomic>
#include <thread>

#include <gtest/gtest.h>

#include "common/transport/clock.h"
#include "common/transport/participant.h"
#include "common/transport/reader.h"
#include "common/transport/writer.h"
#include "tests/unit/transport/dds_test_support.h"

namespace hvss::transport {
namespace {

using namespace std::chrono_literals;
using hvss::v1::ToolCommand;
using testing::DdsTest;
using testing::eventually;
using testing::test_domain_id;
using testing::test_session;

constexpr uint32_t kSeat = 2;

// Writes seat kSeat's command at ~1 kHz from its own thread while it lives, marked with `who`
// (position x) so the reader can tell the writers apart.
class Driver {
 public:
  Driver(const Participant& p, int32_t strength, double who) : writer_(p, strength), who_(who) {}
  ~Driver() { stop(); }
  void start() {
    thread_ = std::thread([this] {
      uint64_t seq = 0;
      while (!stop_.load()) {
        ToolCommand c;
        c.set_seat(kSeat);
        c.set_seq(++seq);
        c.set_device_time_ns(monotonic_ns());
        c.mutable_position()->set_x(who_);
        c.mutable_orientation()->set_w(1);
        writer_.write(kSeat, seq, c);
        std::this_thread::sleep_for(1ms);
      }
    });
  }
  void stop() {
    stop_.store(true);
    if (thread_.joinable()) thread_.join();
  }
  Writer<ToolCommand>& writer() { return writer_; }

 private:
  Writer<ToolCommand> writer_;
  double who_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

class SeatOwnership : public DdsTest {
 protected:
  // x of the newest command the server-side reader delivered for the seat.
  double newest(Reader<ToolCommand>& r) {
    const auto* s = r.latest();
    return s ? s->msg.position().x() : -1;
  }
  // True when, over `window`, every newly delivered command came from `who`.
  bool only_from(Reader<ToolCommand>& r, double who, std::chrono::milliseconds window) {
    const auto end = std::chrono::steady_clock::now() + window;
    while (std::chrono::steady_clock::now() < end) {
      if (newest(r) != who) return false;
      std::this_thread::sleep_for(1ms);
    }
    return true;
  }
};

TEST_F(SeatOwnership, StrongerWriterTakesTheSeatAndGivesItBack) {
  Domain domain(test_domain_id());
  const std::string session = test_session("ownership");
  Participant server(domain, session), trainee_p(domain, session), instructor_p(domain, session);
  Reader<ToolCommand> seat(server, {.seat = kSeat, .on_sample = {}});
  Driver trainee(trainee_p, 0, 1.0);
  trainee.start();
  ASSERT_TRUE(eventually([&] { return newest(seat) == 1.0; }));

  {
    Driver instructor(instructor_p, 10, 2.0);
    instructor.start();
    ASSERT_TRUE(eventually([&] { return newest(seat) == 2.0; })) << "no takeover";
    // While the instructor writes, the trainee's commands (still written at 1 kHz) never reach
    // the seat.
    EXPECT_TRUE(only_from(seat, 2.0, 300ms));
  }  // the instructor's writer is deleted: its instance is unregistered at once

  ASSERT_TRUE(eventually([&] { return newest(seat) == 1.0; })) << "seat not handed back";
  EXPECT_TRUE(only_from(seat, 1.0, 100ms));
}

TEST_F(SeatOwnership, OwnerThatStopsWritingLosesTheSeatWithinItsLease) {
  Domain domain(test_domain_id());
  const std::string session = test_session("lease");
  Participant server(domain, session), trainee_p(domain, session), instructor_p(domain, session);
  Reader<ToolCommand> seat(server, {.seat = kSeat, .on_sample = {}});
  Driver trainee(trainee_p, 0, 1.0);
  Driver instructor(instructor_p, 10, 2.0);
  trainee.start();
  instructor.start();
  ASSERT_TRUE(eventually([&] { return newest(seat) == 2.0; }));
  // The instructor hangs (its writer stays, it just writes no more, as after kill -9 before the
  // participant's own lease ends): the seat must come back to the trainee through the command
  // lease, not after Cyclone's 10 s participant lease.
  instructor.stop();
  const auto stopped = std::chrono::steady_clock::now();
  // Not a timing assertion on the machine's speed: 5 s only tells the 250 ms command lease from
  // the 10 s participant lease that would hand the seat back without it.
  ASSERT_TRUE(eventually([&] { return newest(seat) == 1.0; }, 5s));
  const auto took = std::chrono::steady_clock::now() - stopped;
  RecordProperty(
      "handover_ms",
      static_cast<int>(std::chrono::duration_cast<std::chrono::milliseconds>(took).count()));
}

}  // namespace
}  // namespace hvss::transport
