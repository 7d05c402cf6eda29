// Round-trip latency of ToolCommand -> Feedback the way server and client will run it: receive in
// the listener, hand over to a thread, write from that thread (never from the listener). Printed,
// not asserted (timing is judged by distributions elsewhere; docs/ARCHITECTURE.md). Two set-ups:
//   in-process: two participants of one domain (Cyclone's local delivery, no sockets);
//   udp loopback: two domains of one process that appear as one domain on the wire
//                 (ExternalDomainId), so every sample crosses the lo interface like between two
//                 processes.
#include <atomic>
#include <cstdio>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "common/stats/percentile.h"
#include "common/transport/clock.h"
#include "common/transport/participant.h"
#include "common/transport/reader.h"
#include "common/transport/writer.h"
#include "tests/unit/transport/dds_test_support.h"

namespace hvss::transport {
namespace {

using namespace std::chrono_literals;
using hvss::v1::Feedback;
using hvss::v1::ToolCommand;

class LatencyTest : public testing::DdsTest {};

// A seq handed from a listener to a waiting thread (futex wait/notify via std::atomic).
struct Mailbox {
  std::atomic<uint64_t> seq{0};
  void post(uint64_t s) {
    seq.store(s, std::memory_order_release);
    seq.notify_one();
  }
  // Waits until seq >= want or the deadline; returns the seq seen.
  uint64_t wait_for(uint64_t want, std::chrono::steady_clock::time_point deadline) {
    uint64_t v = seq.load(std::memory_order_acquire);
    while (v < want && std::chrono::steady_clock::now() < deadline) {
      // atomic::wait has no timeout: spin-yield briefly, then block; the ponger wakes us.
      for (int i = 0; i < 64 && v < want; ++i) {
        std::this_thread::yield();
        v = seq.load(std::memory_order_acquire);
      }
      if (v < want) {
        seq.wait(v, std::memory_order_acquire);
        v = seq.load(std::memory_order_acquire);
      }
    }
    return v;
  }
};

struct Result {
  std::vector<double> rtt_us;
  int lost = 0;
};

Result ping_pong(const Participant& client, const Participant& server, int warmup, int n) {
  Mailbox to_server, to_client;
  std::atomic<bool> stop{false};
  Reader<ToolCommand> server_in(server, {.seat = std::nullopt, .on_sample = [&](const auto& s) {
                                           to_server.post(s.header.seq);
                                         }});
  Reader<Feedback> client_in(client, {.seat = 1, .on_sample = [&](const auto& s) {
                                        to_client.post(s.msg.command_seq());
                                      }});
  Writer<ToolCommand> client_out(client);
  Writer<Feedback> server_out(server);
  EXPECT_TRUE(client_out.wait_for_readers(1, 10s));
  EXPECT_TRUE(server_out.wait_for_readers(1, 10s));

  std::thread ponger([&] {
    Feedback fb;
    fb.set_seat(1);
    fb.mutable_force()->set_z(0.5);
    uint64_t done = 0;
    while (!stop.load()) {
      const uint64_t s = to_server.wait_for(done + 1, std::chrono::steady_clock::now() + 50ms);
      if (s <= done) continue;
      done = s;
      fb.set_command_seq(s);
      fb.set_server_time_ns(monotonic_ns());
      server_out.write(1, s, fb);
    }
  });

  Result r;
  ToolCommand c;
  c.set_seat(1);
  c.mutable_orientation()->set_w(1);
  for (int i = 1; i <= warmup + n; ++i) {
    const auto seq = static_cast<uint64_t>(i);
    c.set_seq(seq);
    const int64_t t0 = monotonic_ns();
    c.set_device_time_ns(t0);
    client_out.write(1, seq, c);
    const uint64_t got = to_client.wait_for(seq, std::chrono::steady_clock::now() + 100ms);
    const int64_t t1 = monotonic_ns();
    if (i <= warmup) continue;
    if (got >= seq) {
      r.rtt_us.push_back(static_cast<double>(t1 - t0) * 1e-3);
    } else {
      ++r.lost;
    }
  }
  stop.store(true);
  to_server.post(to_server.seq.load() + 1);  // wake the ponger
  ponger.join();
  return r;
}

void report(const char* name, const Result& r) {
  const auto p = [&](double q) { return stats::percentile(r.rtt_us, q); };
  std::printf(
      "[latency] %-13s n=%zu lost=%d  round trip us: min %.1f  median %.1f  p90 %.1f  "
      "p99 %.1f  max %.1f\n",
      name, r.rtt_us.size(), r.lost, p(0), p(0.5), p(0.9), p(0.99), p(1));
}

TEST_F(LatencyTest, PingPongInProcess) {
  Domain domain(testing::test_domain_id());
  const std::string session = testing::test_session("lat_local");
  Participant client(domain, session);
  Participant server(domain, session);
  const Result r = ping_pong(client, server, 100, 1000);
  report("in-process", r);
  EXPECT_GE(r.rtt_us.size(), 950u);
}

TEST_F(LatencyTest, PingPongUdpLoopback) {
  const uint32_t wire_id = testing::test_domain_id();
  // Local ids differ (Cyclone allows one instance per id and process); the wire id is shared.
  Domain d_client(wire_id, {.external_domain_id = wire_id, .extra_xml = {}});
  Domain d_server(wire_id + 100, {.external_domain_id = wire_id, .extra_xml = {}});
  ASSERT_EQ(d_client.config_source(), ConfigSource::kEmbeddedLoopback);
  const std::string session = testing::test_session("lat_udp");
  Participant client(d_client, session);
  Participant server(d_server, session);
  const Result r = ping_pong(client, server, 100, 1000);
  report("udp loopback", r);
  EXPECT_GE(r.rtt_us.size(), 950u);
}

}  // namespace
}  // namespace hvss::transport
