#pragma once
// The client's DDS side: carries the servo loop's ToolCommands to the server and the
// server's Feedback back into the servo loop, without the servo loop ever waiting on DDS.
//
//   servo tick --publish()--> SpscRing (preallocated, wait-free push; full = counted drop)
//              network thread: pops, writes only the NEWEST command (a pose supersedes older
//              ones; best effort, keep-last 1), notes its send time by seq
//   Cyclone listener thread: Feedback of our seat -> servo::Feedback (local contact model
//              included) -> the servo loop's feedback TripleBuffer (wait-free publish), and the
//              round trip of the command seq it echoes. Feedback driven by another client's
//              commands (an instructor took the seat over: driver_client_id differs) is not
//              handed over, so the servo loop's watchdog fades the force out until it is ours again
//
// Every command also carries, for observers (hvss-view), the servo loop's previous-tick forces, the
// latest round trip, the injected delay and the ownership strength (wire.proto, ToolCommand).
//
// Round trip = receive time of the first Feedback echoing command seq s - the time the network
// thread wrote command s (both CLOCK_MONOTONIC on this machine). It includes the wait for the
// server's next step (up to one server period, 2 ms at 500 Hz), which is part of what a user
// feels. The network thread polls the ring every kPollPeriod: a wake-up from the servo loop would
// be a system call in the tick, which the servo loop never makes.

#include "client/servo/servo_messages.h"
#include "common/concurrency/spsc_ring.h"
#include "common/concurrency/triple_buffer.h"
#include "common/netsim/link_impairment.h"
#include "common/transport/dds_config.h"

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace hvss::transport {
class Participant;
}

namespace hvss::client {

struct ClientNetworkOptions {
  uint32_t domain = 0;
  std::string session = "hvss";
  uint32_t seat = 0;
  std::size_t ring_capacity = 256;  // commands; 256 ms of servo ticks
  transport::DdsConfigOptions dds;  // e.g. the --security fragment (security_config.h)
  // The seat is driven by the live client with the highest strength (topics.h): an instructor
  // takes a trainee's seat over with a higher one and hands it back by stopping.
  int32_t ownership_strength = 0;
  uint64_t client_id = 0;             // 0: a random non-zero id
  netsim::LinkImpairment impairment;  // latency injection on every topic (docs/LATENCY.md); none
};

struct ClientNetworkStats {
  uint64_t commands_sent = 0;
  uint64_t commands_coalesced = 0;  // popped but superseded by a newer one before writing
  uint64_t commands_dropped = 0;    // ring full (the network thread fell behind)
  uint64_t write_failures = 0;
  uint64_t feedback_received = 0;
  uint64_t feedback_dropped = 0;  // failed the transport's checks
  // Feedback for our seat computed from another client's commands (our seat was taken over):
  // not handed to the servo loop, whose watchdog then fades the force out.
  uint64_t feedback_not_ours = 0;
  uint64_t takeovers = 0;  // times the seat went to another client while we were driving it
  uint64_t client_id = 0;
  uint64_t round_trips = 0;  // samples behind the percentiles
  double round_trip_us_median = 0, round_trip_us_p99 = 0, round_trip_us_max = 0;
};

class ClientNetwork final : public servo::CommandSink {
 public:
  static constexpr std::chrono::microseconds kPollPeriod{100};

  // Creates the domain (dds_config.h: loopback unless CYCLONEDDS_URI names a config), the
  // participant and the command writer. Throws std::runtime_error when DDS refuses.
  explicit ClientNetwork(const ClientNetworkOptions& options);
  ~ClientNetwork() override;
  ClientNetwork(const ClientNetwork&) = delete;
  ClientNetwork& operator=(const ClientNetwork&) = delete;

  // Waits until a server's ToolCommand reader is matched; false on timeout.
  bool wait_for_server(std::chrono::milliseconds timeout) const;

  // Starts receiving Feedback into `feedback` (the servo loop's feedback_input(); this object is
  // then its only writer) and the network thread. Call once.
  void start(concurrency::TripleBuffer<servo::Feedback>& feedback);
  // Stops the thread and the reader; stats() is final afterwards. Idempotent.
  void stop();

  // Servo thread: wait-free, no allocation, no system call.
  void publish(const servo::ToolCommand& command) noexcept override;

  uint64_t client_id() const { return client_id_; }

  // Final after stop(); while running, the round-trip percentiles are not safe to read.
  ClientNetworkStats stats() const;

  // The client's participant (domain + session), for further subscribers such as the mesh
  // receiver (mesh_receiver.h); lives as long as this object.
  const transport::Participant& participant() const;

  struct Impl;

 private:
  void network_thread();

  ClientNetworkOptions options_;
  uint64_t client_id_;
  std::unique_ptr<Impl> impl_;
  concurrency::SpscRing<servo::ToolCommand> ring_;
  std::atomic<uint64_t> dropped_{0};
  std::atomic<bool> stop_{false};
  uint64_t last_feedback_ = 0, last_feedback_drops_ = 0;  // the reader's counts when stopped
  std::thread thread_;
};

}  // namespace hvss::client
