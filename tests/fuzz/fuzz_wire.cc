// libFuzzer target: wire message decoding (common/transport/codec.h) as every Reader runs it on a
// received sample (kind, size cap, parse, version, finiteness, structure), then for the mesh
// topics the client's MeshReceiver (client/network/mesh_receiver.h), which applies keyframes and
// delta chains with apply_delta (common/transport/mesh_codec.h). Input format: wire_records.h.
// Nothing here throws by contract, so any exception is a finding, as are crashes, leaks and UB.
//
// Invariants beyond "no crash":
//  * a delivered message passes check_message() and survives encode_payload -> decode_payload
//    unchanged (what a relay or recorder would send on is what it received);
//  * the receiver's reconstruction keeps 3 * vertex_count finite coordinates per object.

#include "client/network/mesh_receiver.h"
#include "common/transport/codec.h"
#include "common/transport/topics.h"
#include "tests/fuzz/fuzz_check.h"
#include "tests/fuzz/wire_records.h"

#include <google/protobuf/stubs/logging.h>
#include <google/protobuf/util/message_differencer.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace {

using hvss::transport::EnvelopeHeader;

// Readers decode into a reused buffer (the latest-slot's back buffer), so one message per topic
// is reused here too: a parse must not leave anything of the previous sample behind.
struct Readers {
  hvss::v1::ToolCommand command;
  hvss::v1::Feedback feedback;
  hvss::v1::MeshKeyframe keyframe;
  hvss::v1::MeshDelta delta;
  hvss::v1::SessionStatus status;
  hvss::client::MeshReceiver receiver;
};

// Decodes one sample; true when the Reader would deliver it.
template <class Msg>
bool receive(const EnvelopeHeader& h, std::span<const std::byte> payload, Msg& msg) {
  if (hvss::transport::decode_payload(h, payload, msg)) return false;
  HVSS_FUZZ_CHECK(!hvss::transport::check_message(msg, h));
  std::string bytes;
  HVSS_FUZZ_CHECK(hvss::transport::encode_payload(msg, bytes));
  // Re-encoding may add the version stamp to a payload that was at the cap; nothing to compare.
  if (bytes.size() >
      hvss::transport::kind_info(hvss::transport::MessageKind<Msg>::value).max_payload_bytes) {
    return true;
  }
  Msg again;
  HVSS_FUZZ_CHECK(!hvss::transport::decode_payload(h, std::as_bytes(std::span(bytes)), again));
  HVSS_FUZZ_CHECK(google::protobuf::util::MessageDifferencer::Equals(msg, again));
  return true;
}

void check_receiver(const hvss::client::MeshReceiver& r) {
  for (const auto& m : r.meshes()) {
    HVSS_FUZZ_CHECK(m.positions.size() == 3ull * m.vertex_count);
    for (const double p : m.positions) HVSS_FUZZ_CHECK(std::isfinite(p));
  }
}

// libprotobuf logs every string field with invalid UTF-8 at ERROR level; at thousands of inputs
// a second that drowns the fuzzer's own output. Drops are what matters, and they are checked.
[[maybe_unused]] const bool kQuietProtobuf = [] {
  google::protobuf::SetLogHandler(nullptr);
  return true;
}();

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::span<const std::byte> in(reinterpret_cast<const std::byte*>(data), size);
  Readers r;
  hvss::fuzz::WireRecord rec;
  uint64_t seq = 0;
  while (hvss::fuzz::next_record(in, rec)) {
    const EnvelopeHeader h{.seat = rec.seat, .seq = ++seq, .send_stamp_ns = 0, .kind = rec.kind};
    switch (rec.topic % hvss::fuzz::kWireTopics) {
      case 0:
        (void)receive(h, rec.payload, r.command);
        break;
      case 1:
        (void)receive(h, rec.payload, r.feedback);
        break;
      case 2:
        if (receive(h, rec.payload, r.keyframe)) (void)r.receiver.on_keyframe(r.keyframe);
        break;
      case 3:
        if (receive(h, rec.payload, r.delta)) (void)r.receiver.on_delta(r.delta);
        break;
      default:
        (void)receive(h, rec.payload, r.status);
        break;
    }
    check_receiver(r.receiver);
  }
  return 0;
}
