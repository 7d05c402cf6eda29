#pragma once
// The DDS envelope's fields without Cyclone's generated C type (proto/dds/hvss_envelope.idl), so
// public headers need no Cyclone include.

#include <cstdint>

#include "common/transport/topics.h"

namespace hvss::transport {

struct EnvelopeHeader {
  uint32_t seat = 0;          // instance key: seat, object id (meshes) or 0 (status)
  uint64_t seq = 0;           // writer's sequence number
  int64_t send_stamp_ns = 0;  // writer's CLOCK_MONOTONIC at write (common/transport/clock.h)
  uint32_t kind = 0;          // Kind as an integer (a raw writer may send any value)
};

// What a reader hands over: the envelope header, the receive stamp and the decoded message.
template <class Msg>
struct Sample {
  EnvelopeHeader header;
  int64_t recv_stamp_ns = 0;  // reader's CLOCK_MONOTONIC when the listener took the sample
  Msg msg;
};

}  // namespace hvss::transport
