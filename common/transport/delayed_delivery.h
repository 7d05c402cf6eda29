#pragma once
// Latency injection at the transport layer (docs/LATENCY.md): envelopes handed to submit() come out
// of `deliver` on this object's own thread when a netsim::DelayLine says so. Used
//  - by RawWriter and RawReader when their participant carries a netsim::LinkImpairment
//    (participant.h): a writer's envelopes reach DDS late, a reader's samples reach its handler
//    late (stamped with the delivery time), so the application code above is unchanged;
//  - by hvss-relay (common/relay/relay.h) between a reader on one domain and a writer on the
//    other, which also keeps DDS writes out of the listener callback (reader.h).
// The delay line decides when (and whether) each envelope is delivered; the payload bytes are
// kept here, outside the line, so a 16 MiB keyframe and a 100-byte pose share one schedule.
//
// Thread-safe submit() (the listener thread, or the application's writing thread); deliver runs
// on the internal thread only, one envelope at a time. Destruction stops the thread; envelopes
// still in flight are dropped (counted in stats().dropped_at_stop).

#include "common/netsim/delay_line.h"
#include "common/transport/envelope.h"

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <span>
#include <thread>
#include <vector>

namespace hvss::transport {

struct DelayedDeliveryStats {
  netsim::DelayLineStats line;  // pushed, lost, refused, delivered, reordered
  std::uint64_t failed = 0;     // deliver returned false (e.g. a DDS write failed)
  std::uint64_t dropped_at_stop = 0;
};

class DelayedDelivery {
 public:
  // Called with the envelope as submitted; returns false when it could not be delivered.
  using Deliver = std::function<bool(const EnvelopeHeader&, std::span<const std::byte> payload)>;

  // Throws std::invalid_argument for a configuration the delay line refuses.
  DelayedDelivery(netsim::DelayLineConfig config, Deliver deliver);
  ~DelayedDelivery();
  DelayedDelivery(const DelayedDelivery&) = delete;
  DelayedDelivery& operator=(const DelayedDelivery&) = delete;

  // Schedules one envelope at CLOCK_MONOTONIC now (copies the payload). Returns what the line did.
  netsim::PushResult submit(const EnvelopeHeader& header, std::span<const std::byte> payload);

  DelayedDeliveryStats stats() const;

 private:
  struct Pending {
    EnvelopeHeader header;
    std::vector<std::byte> payload;
  };
  void run();

  Deliver deliver_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  netsim::DelayLine line_;                    // guarded by mutex_
  std::map<std::uint64_t, Pending> pending_;  // by the line's message seq; guarded by mutex_
  std::uint64_t failed_ = 0;                  // internal thread only, read under mutex_
  bool stop_ = false;
  std::thread thread_;  // last: started after everything it uses
};

}  // namespace hvss::transport
