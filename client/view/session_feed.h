#pragma once
// hvss-view's DDS side: joins a session as hvss-observe does (client/observe/observer.h) and feeds
// a SessionModel (session_model.h) from every kind the session carries: MeshKeyframe (reliable,
// transient-local: a late joiner starts from the latest one per object), MeshDelta, SessionStatus,
// and every seat's ToolCommand and Feedback (best effort; ToolCommand's exclusive ownership gives
// this reader, like the server, the commands of the client that drives each seat).
//
// The readers' listener threads update the model under one mutex and never block on anything
// else (reader.h: no DDS writes from a callback); the web server's thread reads the model under
// the same mutex with with_model(). The viewer only reads the session: the server's writers
// never wait for it (a reliable reader that falls 16 deltas behind on an object resynchronises
// from the next keyframe, topics.h).

#include "client/view/session_model.h"
#include "common/transport/drop_counters.h"

#include <functional>
#include <memory>
#include <mutex>

namespace hvss::transport {
class Participant;
}

namespace hvss::view {

class SessionFeed {
 public:
  // `on_mesh` runs on a listener thread after a keyframe or delta was applied (outside the
  // mutex): the web server's wake-up. `topology` must outlive the feed.
  SessionFeed(const transport::Participant& participant, const observe::SceneTopology& topology,
              SessionModelOptions options, std::function<void()> on_mesh);
  ~SessionFeed();
  SessionFeed(const SessionFeed&) = delete;
  SessionFeed& operator=(const SessionFeed&) = delete;

  // Runs f(const SessionModel&) under the mutex and returns what it returns.
  template <class F>
  auto with_model(F&& f) const {
    const std::lock_guard lock(mu_);
    return f(static_cast<const SessionModel&>(model_));
  }

  // Samples the transport dropped (codec checks), all kinds.
  transport::DropCounts drops() const;

  struct Readers;

 private:
  mutable std::mutex mu_;
  SessionModel model_;
  std::function<void()> on_mesh_;
  std::unique_ptr<Readers> readers_;  // last: destroyed first, so no callback outlives the model
};

}  // namespace hvss::view
