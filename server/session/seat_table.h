#pragma once
// Which seats' tools are in the scene (multi-seat, docs/MULTISEAT.md).
//
// A seat's tool is present while its newest ToolCommand is younger than the lease
// (transport::kCommandLeaseMs): the transport's exclusive ownership already hands each seat the
// commands of one client only (topics.h), and a client that stops writing — killed, hung, cable
// pulled — has its tool withdrawn one lease after its last command, the same lease after which
// DDS passes the seat's ownership to another live client. The tool is then out of the scene
// (loop::ToolTarget::present = false): its loads vanish and the tissue it held springs back.
// A seat comes back with the next fresh command, from any client.
//
// Pure logic on the simulation thread (no DDS, no clock of its own), so tests drive it with
// made-up stamps.

#include "common/session/values.h"

#include <cstdint>
#include <vector>

namespace hvss::session {

struct SeatState {
  bool present = false;
  SeatCommand command;  // the newest one seen (valid once commands > 0)
  uint64_t joins = 0;   // absent -> present transitions
  uint64_t leaves = 0;  // present -> absent (lease expired)
  uint64_t present_steps = 0;
  uint64_t driver_changes = 0;  // the driving client_id changed while present (a takeover)
};

// What one update changed for a seat, for the log.
enum class SeatEvent { kNone, kJoined, kLeft, kDriverChanged };

class SeatTable {
 public:
  SeatTable(int seats, int64_t lease_ns);

  // Seat `seat` at time now_ns with its newest command (nullptr: none has ever arrived).
  SeatEvent update(int seat, const SeatCommand* newest, int64_t now_ns);

  int size() const { return static_cast<int>(seats_.size()); }
  const SeatState& seat(int s) const { return seats_.at(static_cast<std::size_t>(s)); }
  int present_count() const;
  int64_t lease_ns() const { return lease_ns_; }

 private:
  std::vector<SeatState> seats_;
  int64_t lease_ns_;
};

}  // namespace hvss::session
