#pragma once
// What the servo loop exchanges with the network side, as plain trivially copyable values (they
// cross threads: commands through a CommandSink, feedback through a concurrency::TripleBuffer).
// The transport glue (next step, common/transport) converts them to and from the hvss.v1 wire
// messages ToolCommand and Feedback; nothing here depends on DDS or protobuf.

#include "client/render/local_contact_model.h"

#include <array>
#include <cstdint>

namespace hvss::servo {

// One per tick, client -> server.
struct ToolCommand {
  std::uint64_t seq = 0;             // 1, 2, ... per tick
  std::int64_t device_time_ns = 0;   // servo clock when the device was read
  std::array<double, 3> position{};  // m
  std::array<double, 3> velocity{};  // m/s
  std::uint32_t buttons = 0;
  // The forces of the previous tick (trace columns response, mapped, device) and the Eq. 2
  // variance of the device force up to it: what observers show of the client (wire.proto).
  std::uint64_t forces_seq = 0;                          // the tick they belong to; 0: none yet
  std::array<double, 3> response{}, mapped{}, device{};  // N
  std::array<double, 3> device_variance{};               // N^2 per axis
};

// Latest server feedback, server -> client. seq 0 means "nothing received yet".
struct Feedback {
  std::uint64_t seq = 0;                    // envelope sequence number (new value = new seq)
  std::uint64_t command_seq = 0;            // latest ToolCommand the server used
  std::int64_t command_device_time_ns = 0;  // its device_time_ns, echoed (round trip)
  std::int64_t server_time_ns = 0;          // server clock at the end of its step
  std::int64_t receive_time_ns = 0;         // client servo clock when it was received
  std::array<double, 3> force{};            // response force, N, before map and smooth
  render::LocalContactModel model;
};

bool is_finite(const Feedback& feedback) noexcept;

// Where the servo loop puts each tick's command (the network thread's queue, a test's recorder).
// publish() runs inside the tick: it must be wait-free, not allocate and not throw.
class CommandSink {
 public:
  virtual ~CommandSink() = default;
  virtual void publish(const ToolCommand& command) noexcept = 0;
};

}  // namespace hvss::servo
