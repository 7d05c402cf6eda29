#pragma once
// hvss-relay's bridge (docs/LATENCY.md): puts any DDS participant behind a "network". Its own
// folder, above both common/transport and common/netsim (the transport uses the delay line; the
// relay uses both), so neither of those depends on the other's users. Every hvss topic (topics.h)
// is read on side A and written on side B, and the other way round, each direction through its own
// delay line per topic (transport/delayed_delivery.h, netsim/link_impairment.h), so a server on
// domain A and a client on domain B talk as over a slow, jittery or lossy link.
//
//   side A: domain_a / session_a          side B: domain_b / session_b
//   reader(kind) --a_to_b line--> writer(kind)       reader(kind) <--b_to_a line-- writer(kind)
//
// Envelopes are forwarded as they are (seat key, seq, the original send stamp, payload bytes):
// the relay does not decode, so a receiver's one-way latency includes the injected delay and
// every check the receiver makes still applies to the original bytes. The relay's participants
// ignore their own samples (ParticipantOptions::ignore_own_samples), so what it writes on one
// side is never read back and forwarded again. The two sides may share a domain id when their
// sessions (partitions) differ. DDS writes happen on the delay lines' threads, never in a
// listener callback (transport/reader.h).
//
// Reliable topics keep DDS's guarantees on each leg; across the relay a reliable sample is lost
// only if the relay's own line is full (counted).

#include "common/netsim/delay_line.h"
#include "common/transport/topics.h"

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

namespace hvss::relay {

struct RelayOptions {
  std::uint32_t domain_a = 0, domain_b = 1;
  std::string session_a = "hvss", session_b = "hvss";
  // Per direction; nullopt: forwarded with no added delay (still off the listener thread).
  std::optional<netsim::DelayLineConfig> a_to_b, b_to_a;
};

struct RelayDirectionStats {
  std::uint64_t received = 0, forwarded = 0, lost = 0, refused = 0, failed = 0;
};

struct RelayStats {
  // [kind_index][0: a -> b, 1: b -> a]
  std::array<std::array<RelayDirectionStats, 2>, transport::kKindCount> by_kind{};
};

class Relay {
 public:
  // Creates both sides' domains, participants, readers, writers and lines. Throws
  // std::invalid_argument for the same domain and session on both sides (it would relay into
  // itself) or a bad line configuration, std::runtime_error when DDS refuses.
  explicit Relay(const RelayOptions& options);
  ~Relay();
  Relay(const Relay&) = delete;
  Relay& operator=(const Relay&) = delete;

  RelayStats stats() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace hvss::relay
