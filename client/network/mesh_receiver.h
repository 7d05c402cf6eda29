#pragma once
// Receiver side of the mesh stream: rebuilds the server's deformable objects from MeshKeyframe
// (reliable, transient-local: a late joiner gets the latest one per object) and the MeshDeltas
// between them (common/transport/mesh_codec.h: each component within max(scale / 2, threshold) of
// the server's positions at the delta's step).
// MeshReceiver holds the rules (unit-tested without DDS); MeshSubscriber feeds it from DDS.

#include "common/transport/drop_counters.h"
#include "hvss/v1/wire.pb.h"

#include <array>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace hvss::transport {
class Participant;
}

namespace hvss::client {

enum class MeshResult : uint8_t {
  kApplied = 0,
  kNoKeyframe,  // delta for an object with no (in-sync) keyframe yet
  kOutOfOrder,  // delta or keyframe older than the state
  kWrongBase,   // delta not made from the state's step
  kMalformed,
};
inline constexpr std::size_t kMeshResultCount = 5;
const char* to_string(MeshResult r);

struct MeshReceiverStats {
  uint64_t keyframes_applied = 0;
  uint64_t deltas_applied = 0;
  uint64_t resyncs = 0;  // keyframes that brought an out-of-sync object back
  std::array<uint64_t, kMeshResultCount> keyframes_rejected{};  // by MeshResult (kApplied unused)
  std::array<uint64_t, kMeshResultCount> deltas_rejected{};
  uint64_t deltas_rejected_total() const;
};

struct ReceivedMesh {
  uint32_t object_id = 0;
  std::string object;
  uint64_t step = 0;    // server step of `positions`
  bool in_sync = true;  // false: a delta was lost or broken; waiting for the next keyframe
  uint32_t vertex_count = 0;
  std::vector<double> positions;  // x0 y0 z0 x1 ..., m
};

// The rules (no DDS, no threads, so unit-tested directly):
//  * a keyframe (re)starts an object: its positions become the state at keyframe.step. A keyframe
//    older than a state that is in sync is stale (the transient-local copy arriving after live
//    deltas moved on) and ignored; one of the wrong size, or with another name or vertex count
//    than the object's first keyframe (topology comes from the scene and never changes), is
//    malformed and dropped;
//  * a delta applies only on top of the exact state it was made from: base_step == the state's
//    step. Otherwise it is rejected and counted, never applied:
//      out_of_order  delta.step <= state step (a duplicate, or older than a newer keyframe);
//      wrong_base    base_step != state step < delta.step: a delta in between was lost, so the
//                    state can no longer follow the chain: the object is OUT OF SYNC;
//      no_keyframe   no keyframe yet for the object, or out of sync: waits for the next keyframe;
//      malformed     name or sizes inconsistent, indices not strictly increasing or out of range,
//                    scale not positive and finite, step <= base_step. If it was the delta the
//                    state was waiting for (base_step == state step) the chain is broken, and the
//                    object goes out of sync too.
//  * the next keyframe resynchronises an out-of-sync object (counted in resyncs).
class MeshReceiver {
 public:
  MeshResult on_keyframe(const hvss::v1::MeshKeyframe& kf);
  MeshResult on_delta(const hvss::v1::MeshDelta& delta);

  // nullptr until a keyframe of that object was applied.
  const ReceivedMesh* mesh(uint32_t object_id) const;
  std::span<const ReceivedMesh> meshes() const { return meshes_; }
  const MeshReceiverStats& stats() const { return stats_; }

 private:
  ReceivedMesh* find(uint32_t object_id);
  MeshResult reject_delta(MeshResult r) {
    ++stats_.deltas_rejected[static_cast<std::size_t>(r)];
    return r;
  }
  MeshResult reject_keyframe(MeshResult r) {
    ++stats_.keyframes_rejected[static_cast<std::size_t>(r)];
    return r;
  }

  std::vector<ReceivedMesh> meshes_;  // few objects: a linear search is cheapest
  MeshReceiverStats stats_;
};

struct MeshSubscriberSnapshot {
  MeshReceiverStats stats;
  transport::DropCounts keyframe_drops, delta_drops;  // dropped by the transport's checks
  std::vector<ReceivedMesh> meshes;
  std::optional<hvss::v1::SessionState> server_state;  // latest SessionStatus seen
  uint64_t server_step = 0;                            // its server_step
  double server_rate_hz = 0;                           // its server_rate_hz (step -> time)
  uint64_t payload_bytes = 0;  // protobuf bytes of every valid keyframe, delta and status received
  std::string scene;           // its scene name
  uint32_t seats = 0, seats_connected = 0;  // its seats, and those whose tool is in the scene
};

// MeshSubscriber wires a MeshReceiver to DDS: the transport's Readers drop malformed payloads
// first (codec.h, counted as transport drops), their listener callbacks feed the receiver under a
// mutex (the network side, never the servo thread), and SessionStatus tells which step the server
// ended at (SESSION_STOPPING carries the step of its last mesh message, so
// wait_for_final_step() can tell when the reconstruction is the server's final mesh).
class MeshSubscriber {
 public:
  // Subscribes to MeshKeyframe, MeshDelta and SessionStatus on the participant's session.
  explicit MeshSubscriber(const transport::Participant& participant);
  ~MeshSubscriber();
  MeshSubscriber(const MeshSubscriber&) = delete;
  MeshSubscriber& operator=(const MeshSubscriber&) = delete;

  MeshSubscriberSnapshot snapshot() const;

  // Waits until the server said SESSION_STOPPING and every object it announced is in sync at the
  // step it announced (its final mesh). False on timeout.
  bool wait_for_final_step(std::chrono::milliseconds timeout) const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace hvss::client
