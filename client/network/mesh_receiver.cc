#include "client/network/mesh_receiver.h"

#include "common/transport/mesh_codec.h"
#include "common/transport/participant.h"
#include "common/transport/reader.h"

#include <algorithm>
#include <cmath>

namespace hvss::client {

const char* to_string(MeshResult r) {
  switch (r) {
    case MeshResult::kApplied:
      return "applied";
    case MeshResult::kNoKeyframe:
      return "no_keyframe";
    case MeshResult::kOutOfOrder:
      return "out_of_order";
    case MeshResult::kWrongBase:
      return "wrong_base";
    case MeshResult::kMalformed:
      return "malformed";
  }
  return "?";
}

uint64_t MeshReceiverStats::deltas_rejected_total() const {
  uint64_t t = 0;
  for (auto v : deltas_rejected) t += v;
  return t;
}

ReceivedMesh* MeshReceiver::find(uint32_t object_id) {
  for (auto& m : meshes_) {
    if (m.object_id == object_id) return &m;
  }
  return nullptr;
}

const ReceivedMesh* MeshReceiver::mesh(uint32_t object_id) const {
  for (const auto& m : meshes_) {
    if (m.object_id == object_id) return &m;
  }
  return nullptr;
}

MeshResult MeshReceiver::on_keyframe(const hvss::v1::MeshKeyframe& kf) {
  // The transport checked these already; the receiver does not rely on every caller having used
  // it (tests, replay tools).
  if (static_cast<uint64_t>(kf.positions_size()) != 3ull * kf.vertex_count()) {
    return reject_keyframe(MeshResult::kMalformed);
  }
  for (float p : kf.positions()) {
    if (!std::isfinite(p)) return reject_keyframe(MeshResult::kMalformed);
  }
  ReceivedMesh* m = find(kf.object_id());
  if (m) {
    if (m->object != kf.object() || m->vertex_count != kf.vertex_count()) {
      return reject_keyframe(MeshResult::kMalformed);
    }
    // An in-sync state newer than the keyframe already holds everything the keyframe says.
    if (m->in_sync && kf.step() < m->step) return reject_keyframe(MeshResult::kOutOfOrder);
    if (!m->in_sync) ++stats_.resyncs;
  } else {
    m = &meshes_.emplace_back();
    m->object_id = kf.object_id();
    m->object = kf.object();
    m->vertex_count = kf.vertex_count();
  }
  m->positions.assign(kf.positions().begin(), kf.positions().end());
  m->step = kf.step();
  m->in_sync = true;
  ++stats_.keyframes_applied;
  return MeshResult::kApplied;
}

MeshResult MeshReceiver::on_delta(const hvss::v1::MeshDelta& d) {
  ReceivedMesh* m = find(d.object_id());
  if (!m) return reject_delta(MeshResult::kNoKeyframe);
  // Structure first: whatever its steps say, a broken delta is never applied.
  bool malformed = d.object() != m->object || d.displacements_size() != 3 * d.indices_size() ||
                   !(d.scale_m() > 0) || !std::isfinite(d.scale_m()) || d.step() <= d.base_step();
  for (int i = 0; !malformed && i < d.indices_size(); ++i) {
    malformed = d.indices(i) >= m->vertex_count || (i > 0 && d.indices(i) <= d.indices(i - 1));
  }
  if (malformed) {
    // If this was the delta the state was waiting for, the chain is broken from here on.
    if (m->in_sync && d.base_step() == m->step && d.object() == m->object) m->in_sync = false;
    return reject_delta(MeshResult::kMalformed);
  }
  if (!m->in_sync) return reject_delta(MeshResult::kNoKeyframe);
  if (d.step() <= m->step) return reject_delta(MeshResult::kOutOfOrder);
  if (d.base_step() != m->step) {
    m->in_sync = false;  // a delta in between is missing: only a keyframe can repair the state
    return reject_delta(MeshResult::kWrongBase);
  }
  if (!transport::apply_delta(d, m->positions)) return reject_delta(MeshResult::kMalformed);
  m->step = d.step();
  ++stats_.deltas_applied;
  return MeshResult::kApplied;
}

struct MeshSubscriber::Impl {
  // Listener threads (one per reader, possibly different ones): everything below mu.
  void on_keyframe(const transport::Sample<hvss::v1::MeshKeyframe>& s) {
    const std::lock_guard lock(mu);
    payload_bytes += s.msg.ByteSizeLong();
    receiver.on_keyframe(s.msg);
    cv.notify_all();
  }
  void on_delta(const transport::Sample<hvss::v1::MeshDelta>& s) {
    const std::lock_guard lock(mu);
    payload_bytes += s.msg.ByteSizeLong();
    receiver.on_delta(s.msg);
    cv.notify_all();
  }
  void on_status(const transport::Sample<hvss::v1::SessionStatus>& s) {
    const std::lock_guard lock(mu);
    payload_bytes += s.msg.ByteSizeLong();
    state = s.msg.state();
    server_step = s.msg.server_step();
    server_rate_hz = s.msg.server_rate_hz();
    scene = s.msg.scene();
    seats = static_cast<uint32_t>(s.msg.seats_size());
    seats_connected = 0;
    for (const auto& seat : s.msg.seats()) seats_connected += seat.connected() ? 1 : 0;
    objects.assign(s.msg.objects().begin(), s.msg.objects().end());
    cv.notify_all();
  }

  // Under mu: the server has stopped and every object it named is in sync at its final step.
  bool at_final_step() const {
    if (state != hvss::v1::SESSION_STOPPING) return false;
    for (const auto& name : objects) {
      const auto it = std::find_if(receiver.meshes().begin(), receiver.meshes().end(),
                                   [&](const ReceivedMesh& m) { return m.object == name; });
      if (it == receiver.meshes().end() || !it->in_sync || it->step != server_step) return false;
    }
    return true;
  }

  mutable std::mutex mu;
  mutable std::condition_variable cv;
  MeshReceiver receiver;
  std::optional<hvss::v1::SessionState> state;
  uint64_t server_step = 0;
  double server_rate_hz = 0;
  uint64_t payload_bytes = 0;
  std::string scene;
  uint32_t seats = 0, seats_connected = 0;
  std::vector<std::string> objects;
  // Last: destroyed first, so no callback runs into the members above.
  std::optional<transport::Reader<hvss::v1::MeshKeyframe>> keyframes;
  std::optional<transport::Reader<hvss::v1::MeshDelta>> deltas;
  std::optional<transport::Reader<hvss::v1::SessionStatus>> status;
};

MeshSubscriber::MeshSubscriber(const transport::Participant& participant)
    : impl_(std::make_unique<Impl>()) {
  Impl* impl = impl_.get();
  // Deltas before keyframes: a keyframe received first can then never miss the deltas after it.
  impl->deltas.emplace(participant, transport::Reader<hvss::v1::MeshDelta>::Options{
                                        .seat = std::nullopt,
                                        .on_sample = [impl](const auto& s) { impl->on_delta(s); }});
  impl->keyframes.emplace(
      participant,
      transport::Reader<hvss::v1::MeshKeyframe>::Options{
          .seat = std::nullopt, .on_sample = [impl](const auto& s) { impl->on_keyframe(s); }});
  impl->status.emplace(participant, transport::Reader<hvss::v1::SessionStatus>::Options{
                                        .seat = std::nullopt, .on_sample = [impl](const auto& s) {
                                          impl->on_status(s);
                                        }});
}

MeshSubscriber::~MeshSubscriber() {
  // Readers first (each waits for a callback in progress), then the state they fed.
  impl_->status.reset();
  impl_->keyframes.reset();
  impl_->deltas.reset();
}

MeshSubscriberSnapshot MeshSubscriber::snapshot() const {
  MeshSubscriberSnapshot s;
  s.keyframe_drops = impl_->keyframes->drops();
  s.delta_drops = impl_->deltas->drops();
  const std::lock_guard lock(impl_->mu);
  s.stats = impl_->receiver.stats();
  s.meshes.assign(impl_->receiver.meshes().begin(), impl_->receiver.meshes().end());
  s.server_state = impl_->state;
  s.server_step = impl_->server_step;
  s.server_rate_hz = impl_->server_rate_hz;
  s.payload_bytes = impl_->payload_bytes;
  s.scene = impl_->scene;
  s.seats = impl_->seats;
  s.seats_connected = impl_->seats_connected;
  return s;
}

bool MeshSubscriber::wait_for_final_step(std::chrono::milliseconds timeout) const {
  std::unique_lock lock(impl_->mu);
  return impl_->cv.wait_for(lock, timeout, [this] { return impl_->at_final_step(); });
}

}  // namespace hvss::client
