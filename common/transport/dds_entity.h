#pragma once
// Internal (not installed with the public headers' promise): RAII owner of one Cyclone entity
// handle and the pieces of Participant shared with the endpoints. Only .cc files include this.

#include <array>
#include <memory>
#include <string>
#include <utility>

#include <dds/dds.h>

#include "common/transport/participant.h"
#include "common/transport/topics.h"

namespace hvss::transport::detail {

// dds_delete() on destruction; also deletes the entity's children, which is why parents are held
// by shared_ptr from everything created under them.
class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t e) : e_(e) {}
  ~Entity() { reset(); }
  Entity(Entity&& o) noexcept : e_(std::exchange(o.e_, 0)) {}
  Entity& operator=(Entity&& o) noexcept {
    if (this != &o) {
      reset();
      e_ = std::exchange(o.e_, 0);
    }
    return *this;
  }
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;

  dds_entity_t get() const { return e_; }
  void reset() {
    if (e_ > 0) dds_delete(e_);
    e_ = 0;
  }

 private:
  dds_entity_t e_ = 0;
};

// Throws std::runtime_error("<what>: <Cyclone's message>") when rc is an error, returns rc.
dds_entity_t check(dds_entity_t rc, const std::string& what);

// QoS of a kind (topics.h table) for topic, writer and reader alike; caller dds_delete_qos().
// ignore_own: endpoints ignore samples of their own participant (ParticipantOptions).
dds_qos_t* make_qos(Kind kind, bool ignore_own = false);

}  // namespace hvss::transport::detail

namespace hvss::transport {

struct Domain::Handle {
  detail::Entity domain;
  uint32_t id = 0;
  ConfigSource source = ConfigSource::kEmbeddedLoopback;
};

struct Participant::Impl {
  // Declared first so it is destroyed last: the domain outlives its participant.
  std::shared_ptr<Domain::Handle> domain;
  std::string session;
  ParticipantOptions options;
  detail::Entity participant;
  detail::Entity publisher;
  detail::Entity subscriber;
  std::array<detail::Entity, kKindCount> topics;  // by kind_index()

  ~Impl() {
    // Children before parents, explicitly (member order would do it too, but this is the
    // invariant that matters).
    for (auto& t : topics) t.reset();
    subscriber.reset();
    publisher.reset();
    participant.reset();
  }
};

}  // namespace hvss::transport
