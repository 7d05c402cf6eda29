#pragma once
// Untyped endpoints: envelopes with opaque payload bytes on one kind's topic. Writer<Msg> and
// Reader<Msg> (writer.h, reader.h) are built on these; they are public for tools that forward
// bytes without decoding (relays, latency injection) and for tests that must send malformed
// envelopes.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>

#include "common/transport/envelope.h"
#include "common/transport/participant.h"
#include "common/transport/topics.h"

namespace hvss::transport {

enum class WriteStatus {
  kOk,
  kTooLarge,         // payload above the kind's cap: not sent
  kInvalid,          // Writer<Msg> only: the message would be dropped by readers: not sent
  kSerializeFailed,  // Writer<Msg> only: protobuf refused
  kDdsError,         // dds_write failed (e.g. reliable write timed out)
};
const char* to_string(WriteStatus s);

class RawWriter {
 public:
  // ownership_strength: for kinds with exclusive ownership (topics.h), readers take an instance
  // from the live writer with the highest strength.
  RawWriter(const Participant& participant, Kind kind, int32_t ownership_strength = 0);
  ~RawWriter();
  RawWriter(RawWriter&&) noexcept;
  RawWriter& operator=(RawWriter&&) noexcept;

  // Sends the header and payload as given (a stamp of 0 is replaced by monotonic_ns() now).
  // Enforces only the size cap. Not thread-safe per writer; do not call from a Reader callback
  // (reliable writes from listener callbacks intermittently time out on Cyclone 0.10).
  WriteStatus write(const EnvelopeHeader& header, std::span<const std::byte> payload);

  Kind kind() const;
  std::size_t matched_readers() const;
  // Polls until at least n readers are matched; false on timeout.
  bool wait_for_readers(std::size_t n, std::chrono::milliseconds timeout) const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

class RawReader {
 public:
  // Runs on a Cyclone listener thread for every valid sample, in arrival order per writer. The
  // payload view is valid only during the call. Must not write to DDS and should return quickly.
  using Handler =
      std::function<void(const EnvelopeHeader&, int64_t recv_stamp_ns, std::span<const std::byte>)>;

  RawReader(const Participant& participant, Kind kind, Handler handler);
  // Stops the listener: returns after any handler call in progress has finished.
  ~RawReader();
  RawReader(const RawReader&) = delete;
  RawReader& operator=(const RawReader&) = delete;

  Kind kind() const;
  std::size_t matched_writers() const;
  bool wait_for_writers(std::size_t n, std::chrono::milliseconds timeout) const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace hvss::transport
