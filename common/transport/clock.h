#pragma once
// The transport's one clock: CLOCK_MONOTONIC in nanoseconds. Envelope send stamps, receive stamps
// and the wire messages' *_time_ns fields all use it, so on one machine (loopback tests, seats on
// the server host) receive - send is the one-way latency. It never jumps with NTP, unlike the
// realtime clock DDS uses for its own source timestamps. Across machines compare only stamps taken
// on the same side.

#include <cstdint>
#include <ctime>

namespace hvss::transport {

inline int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

}  // namespace hvss::transport
