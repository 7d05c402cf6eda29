#pragma once
// What a process (or a relay) does to the messages of every hvss topic it reads or writes when
// latency is injected (docs/LATENCY.md): one delay-line configuration per direction, derived per
// topic.
//
//   inbound   samples a participant RECEIVES pass through a delay line before its readers see
//             them (the receive stamp is the delivery time, so measured latencies include it);
//   outbound  messages a participant WRITES pass through a delay line before they reach DDS
//             (the envelope keeps the time the application wrote, so a receiver's one-way
//             latency includes it).
// Both directions of one process: the round trip grows by twice the delay (common case:
// impair only the client, `--net-delay 50` = 100 ms more round trip).
//
// Per topic (for_topic): every topic gets its own line and its own seed (one message kind's
// losses do not shift another's), and RELIABLE topics (mesh keyframes and deltas, session status)
// get the delay and jitter but neither loss nor reordering: DDS retransmits a reliable sample and
// delivers it in order, so what the application sees of a lossy link there is delay, never a gap.
// Best-effort topics (tool commands, feedback) get the whole configuration.

#include "common/netsim/delay_line.h"

#include <cstdint>
#include <optional>
#include <string>

namespace hvss::netsim {

struct LinkImpairment {
  std::optional<DelayLineConfig> inbound;
  std::optional<DelayLineConfig> outbound;

  bool any() const { return inbound.has_value() || outbound.has_value(); }
};

// The line for one topic: `topic` (a small integer, e.g. the message kind) separates the seeds;
// a reliable topic keeps delay and jitter only (FIFO, no loss; a trace's lost entries replay
// the delay before them).
DelayLineConfig for_topic(const DelayLineConfig& config, std::uint32_t topic, bool reliable);

// One line of text for the start-up log: "delay 50 ms, jitter uniform sigma 10 ms, loss
// Gilbert-Elliott 5 % (mean burst 4), fifo, seed 1" or "trace FILE (N messages)".
std::string describe(const DelayLineConfig& config);
// "inbound: <describe>; outbound: <describe>" (a direction left out says "none").
std::string describe(const LinkImpairment& impairment);

// Latency the impairment adds to one round trip on average: each direction's fixed delay, plus a
// lognormal jitter's mean (it only ever adds; the other jitters have mean 0). A trace counts 0.
double round_trip_delay_s(const LinkImpairment& impairment);

}  // namespace hvss::netsim
