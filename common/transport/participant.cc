#include "common/transport/participant.h"

#include <stdexcept>

#include "common/transport/dds_entity.h"
#include "hvss_envelope.h"

namespace hvss::transport {
namespace detail {

dds_entity_t check(dds_entity_t rc, const std::string& what) {
  if (rc < 0) throw std::runtime_error(what + ": " + dds_strretcode(rc));
  return rc;
}

dds_qos_t* make_qos(Kind kind) {
  const TopicQos& q = kind_info(kind).qos;
  dds_qos_t* qos = dds_create_qos();
  if (q.reliable) {
    // A reliable write blocks at most this long for acknowledgements when resources are short;
    // keep-last histories never wait for slow readers, they overwrite.
    dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  } else {
    dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
  }
  dds_qset_durability(qos,
                      q.transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, q.history_depth);
  if (q.exclusive_ownership) dds_qset_ownership(qos, DDS_OWNERSHIP_EXCLUSIVE);
  if (q.liveliness_lease_ms > 0) {
    dds_qset_liveliness(qos, DDS_LIVELINESS_MANUAL_BY_TOPIC, DDS_MSECS(q.liveliness_lease_ms));
  }
  // Transient-local is served from the writer's own keep-last history, so the depth above is
  // also what a late joiner receives per instance.
  return qos;
}

}  // namespace detail

Domain::Domain(uint32_t domain_id, const DdsConfigOptions& options)
    : handle_(std::make_shared<Handle>()) {
  const DdsConfig cfg = resolve_dds_config(options);
  // Never NULL/"" here: that would be Cyclone's built-in default (eth0, multicast).
  handle_->domain = detail::Entity(detail::check(
      dds_create_domain(domain_id, cfg.config.c_str()),
      "dds_create_domain(" + std::to_string(domain_id) + ", " + to_string(cfg.source) + ")"));
  handle_->id = domain_id;
  handle_->source = cfg.source;
}

Domain::~Domain() = default;
Domain::Domain(Domain&&) noexcept = default;
Domain& Domain::operator=(Domain&&) noexcept = default;
uint32_t Domain::id() const { return handle_->id; }
ConfigSource Domain::config_source() const { return handle_->source; }

Participant::Participant(const Domain& domain, std::string session)
    : impl_(std::make_shared<Impl>()) {
  if (!domain.handle_) throw std::invalid_argument("hvss transport: moved-from Domain");
  impl_->domain = domain.handle_;
  impl_->session = std::move(session);
  impl_->participant = detail::Entity(detail::check(
      dds_create_participant(domain.id(), nullptr, nullptr), "dds_create_participant"));

  dds_qos_t* pq = dds_create_qos();
  dds_qset_partition1(pq, impl_->session.c_str());
  const dds_entity_t pub = dds_create_publisher(impl_->participant.get(), pq, nullptr);
  const dds_entity_t sub = dds_create_subscriber(impl_->participant.get(), pq, nullptr);
  dds_delete_qos(pq);
  impl_->publisher = detail::Entity(detail::check(pub, "dds_create_publisher"));
  impl_->subscriber = detail::Entity(detail::check(sub, "dds_create_subscriber"));

  for (std::size_t i = 0; i < kKindCount; ++i) {
    const KindInfo& info = kind_info(static_cast<Kind>(i + 1));
    dds_qos_t* tq = detail::make_qos(info.kind);
    const std::string topic(info.topic);
    const dds_entity_t t =
        dds_create_topic(impl_->participant.get(), &hvss_Envelope_desc, topic.c_str(), tq, nullptr);
    dds_delete_qos(tq);
    impl_->topics[i] = detail::Entity(detail::check(t, "dds_create_topic(" + topic + ")"));
  }
}

Participant::~Participant() = default;
Participant::Participant(Participant&&) noexcept = default;
Participant& Participant::operator=(Participant&&) noexcept = default;
const std::string& Participant::session() const { return impl_->session; }
uint32_t Participant::domain_id() const { return impl_->domain->id; }

}  // namespace hvss::transport
