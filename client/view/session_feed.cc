#include "client/view/session_feed.h"

#include "common/transport/participant.h"
#include "common/transport/reader.h"

#include <optional>

namespace hvss::view {

struct SessionFeed::Readers {
  // Deltas before keyframes (as MeshSubscriber): a keyframe received first never misses the
  // deltas made from it.
  std::optional<transport::Reader<v1::MeshDelta>> deltas;
  std::optional<transport::Reader<v1::MeshKeyframe>> keyframes;
  std::optional<transport::Reader<v1::SessionStatus>> status;
  std::optional<transport::Reader<v1::ToolCommand>> commands;
  std::optional<transport::Reader<v1::Feedback>> feedback;
};

namespace {

// A reader of every seat or object whose samples go into the model by `apply`, under `mu`; then,
// outside the mutex, `wake` (if given).
template <class Msg, class Apply>
void subscribe(std::optional<transport::Reader<Msg>>& reader,
               const transport::Participant& participant, std::mutex& mu,
               const std::function<void()>* wake, Apply apply) {
  reader.emplace(participant,
                 typename transport::Reader<Msg>::Options{
                     .seat = std::nullopt, .on_sample = [&mu, wake, apply](const auto& s) {
                       {
                         const std::lock_guard lock(mu);
                         apply(s.msg, s.recv_stamp_ns);
                       }
                       if (wake && *wake) (*wake)();
                     }});
}

}  // namespace

SessionFeed::SessionFeed(const transport::Participant& participant,
                         const observe::SceneTopology& topology, SessionModelOptions options,
                         std::function<void()> on_mesh)
    : model_(topology, std::move(options)),
      on_mesh_(std::move(on_mesh)),
      readers_(std::make_unique<Readers>()) {
  SessionModel* m = &model_;
  const std::function<void()>* wake = &on_mesh_;
  subscribe(readers_->deltas, participant, mu_, wake,
            [m](const auto& d, int64_t t) { m->on_delta(d, t); });
  subscribe(readers_->keyframes, participant, mu_, wake,
            [m](const auto& k, int64_t t) { m->on_keyframe(k, t); });
  subscribe(readers_->status, participant, mu_, nullptr,
            [m](const auto& s, int64_t t) { m->on_status(s, t); });
  subscribe(readers_->commands, participant, mu_, nullptr,
            [m](const auto& c, int64_t t) { m->on_command(c, t); });
  subscribe(readers_->feedback, participant, mu_, nullptr,
            [m](const auto& f, int64_t t) { m->on_feedback(f, t); });
}

SessionFeed::~SessionFeed() {
  // Each reset waits for a callback in progress.
  readers_->feedback.reset();
  readers_->commands.reset();
  readers_->status.reset();
  readers_->keyframes.reset();
  readers_->deltas.reset();
}

transport::DropCounts SessionFeed::drops() const {
  transport::DropCounts total;
  const auto add = [&total](const transport::DropCounts& d) {
    for (std::size_t r = 0; r < total.by_reason.size(); ++r) total.by_reason[r] += d.by_reason[r];
  };
  add(readers_->deltas->drops());
  add(readers_->keyframes->drops());
  add(readers_->status->drops());
  add(readers_->commands->drops());
  add(readers_->feedback->drops());
  return total;
}

}  // namespace hvss::view
