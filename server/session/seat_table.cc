#include "server/session/seat_table.h"

#include <stdexcept>

namespace hvss::session {

SeatTable::SeatTable(int seats, int64_t lease_ns)
    : seats_(static_cast<std::size_t>(seats)), lease_ns_(lease_ns) {
  if (seats < 1) throw std::invalid_argument("SeatTable: at least one seat");
  if (lease_ns <= 0) throw std::invalid_argument("SeatTable: lease must be > 0");
}

SeatEvent SeatTable::update(int seat, const SeatCommand* newest, int64_t now_ns) {
  SeatState& s = seats_.at(static_cast<std::size_t>(seat));
  // Fresh: arrived within the lease. A command stamped after now (clock read before the
  // listener's stamp) is fresh too.
  const bool fresh = newest != nullptr && now_ns - newest->receive_ns < lease_ns_;
  SeatEvent event = SeatEvent::kNone;
  if (fresh && !s.present) {
    ++s.joins;
    event = SeatEvent::kJoined;
  } else if (!fresh && s.present) {
    ++s.leaves;
    event = SeatEvent::kLeft;
  } else if (fresh && s.present && newest->client_id != s.command.client_id) {
    ++s.driver_changes;
    event = SeatEvent::kDriverChanged;
  }
  s.present = fresh;
  if (newest != nullptr) s.command = *newest;
  if (s.present) ++s.present_steps;
  return event;
}

int SeatTable::present_count() const {
  int n = 0;
  for (const SeatState& s : seats_) n += s.present ? 1 : 0;
  return n;
}

}  // namespace hvss::session
