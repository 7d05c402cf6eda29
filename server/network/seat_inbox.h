#pragma once
// The newest ToolCommand of every seat, handed from Cyclone's listener thread to the simulation
// thread: one latest-value slot per seat (wait-free both sides, no allocation), filled by a single
// ToolCommand reader's callback. A command for a seat the server does not have is dropped and
// counted (unknown_seat), never applied.

#include "common/concurrency/triple_buffer.h"
#include "common/session/values.h"
#include "common/transport/reader.h"
#include "common/transport/wire_values.h"

#include <atomic>
#include <cstdint>
#include <memory>

namespace hvss::network {

class SeatInbox {
 public:
  explicit SeatInbox(int seats)
      : seats_(seats),
        slots_(std::make_unique<concurrency::TripleBuffer<session::SeatCommand>[]>(
            static_cast<std::size_t>(seats))),
        delivered_(std::make_unique<std::atomic<uint64_t>[]>(static_cast<std::size_t>(seats))) {}

  // Listener thread only (one reader's callback).
  void deliver(const transport::Sample<v1::ToolCommand>& s) {
    const uint32_t seat = s.header.seat;
    if (seat >= static_cast<uint32_t>(seats_)) {
      unknown_seat_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    slots_[seat].back() = transport::seat_command(s.msg, s.recv_stamp_ns);
    slots_[seat].publish();
    delivered_[seat].fetch_add(1, std::memory_order_relaxed);
  }

  // Simulation thread only: the seat's newest command, or nullptr before its first.
  const session::SeatCommand* newest(int seat) {
    return slots_[static_cast<std::size_t>(seat)].read();
  }

  uint64_t delivered(int seat) const {
    return delivered_[static_cast<std::size_t>(seat)].load(std::memory_order_relaxed);
  }
  uint64_t unknown_seat() const { return unknown_seat_.load(std::memory_order_relaxed); }
  int seats() const { return seats_; }

 private:
  int seats_;
  std::unique_ptr<concurrency::TripleBuffer<session::SeatCommand>[]> slots_;
  std::unique_ptr<std::atomic<uint64_t>[]> delivered_;
  std::atomic<uint64_t> unknown_seat_{0};
};

}  // namespace hvss::network
