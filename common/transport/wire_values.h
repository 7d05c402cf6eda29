#pragma once
// The session's plain values (common/session/values.h) to and from their hvss.v1 wire messages:
// the one place each field crosses, for hvss-client, hvss-server and the latency bench alike.
// The to_wire functions fill a message the caller reuses (no allocation once its repeated field
// has grown); the seat and the sender's client_id are the caller's (set once per writer).

#include "common/session/values.h"
#include "hvss/v1/wire.pb.h"

#include <cstdint>

namespace hvss::transport {

// ToolCommand: seq, device_time_ns, position, velocity, buttons and the previous tick's forces
// (not seat, client_id, orientation, round_trip_s).
void to_wire(const session::ToolCommand& command, v1::ToolCommand& out);
// The server's view of a received command, stamped with its arrival time.
session::SeatCommand seat_command(const v1::ToolCommand& message, std::int64_t receive_ns);

void to_wire(const session::ContactModel& model, v1::LocalContactModel& out);
// A model is valid only with exactly 9 stiffness entries.
session::ContactModel contact_model(const v1::LocalContactModel& message);

// Feedback: every field but the seat (server_step = feedback.seq).
void to_wire(const session::Feedback& feedback, v1::Feedback& out);
// The client's view: seq is the envelope's sequence number, receive_ns its arrival time.
session::Feedback feedback(const v1::Feedback& message, std::uint64_t seq, std::int64_t receive_ns);

}  // namespace hvss::transport
