#pragma once
// What the servo loop exchanges with the network side: the session's plain, trivially copyable
// values (common/session/values.h; they cross threads: commands through a CommandSink, feedback
// through a concurrency::TripleBuffer). common/transport/wire_values.h converts them to and from
// the hvss.v1 wire messages ToolCommand and Feedback; nothing here depends on DDS or protobuf.

#include "client/render/local_contact_model.h"
#include "common/session/values.h"

namespace hvss::servo {

// One per tick, client -> server.
using ToolCommand = session::ToolCommand;
// Latest server feedback, server -> client. seq 0 means "nothing received yet"; a new value has
// a new seq.
using Feedback = session::Feedback;

bool is_finite(const Feedback& feedback) noexcept;

// Where the servo loop puts each tick's command (the network thread's queue, a test's recorder).
// publish() runs inside the tick: it must be wait-free, not allocate and not throw.
class CommandSink {
 public:
  virtual ~CommandSink() = default;
  virtual void publish(const ToolCommand& command) noexcept = 0;
};

}  // namespace hvss::servo
