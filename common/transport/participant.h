#pragma once
// RAII DDS domain and participant. Cyclone's types stay in participant.cc (pimpl).
//
//   Domain domain(42);                      // config per dds_config.h (loopback unless
//   Participant p(domain, "session-a");     //   CYCLONEDDS_URI names another)
//   Writer<hvss::v1::ToolCommand> w(p);     // writer.h / reader.h
//
// A session is a DDS partition: the participant's publisher and subscriber use the session name
// as their only partition, so sessions on one domain never see each other's samples.
//
// Cyclone allows one domain instance per domain id per process, so several participants of one
// process (a test's "server" and "client", a relay) share one Domain. Participants, writers and
// readers keep what they were created from alive (shared ownership), so destruction order does
// not matter.

#include <cstdint>
#include <memory>
#include <string>

#include "common/netsim/link_impairment.h"
#include "common/transport/dds_config.h"

namespace hvss::transport {

class Domain {
 public:
  // Creates the domain with resolve_dds_config(options). Throws std::runtime_error when Cyclone
  // refuses (bad config, interface missing, domain id already created in this process).
  explicit Domain(uint32_t domain_id, const DdsConfigOptions& options = {});
  ~Domain();
  Domain(Domain&&) noexcept;
  Domain& operator=(Domain&&) noexcept;
  Domain(const Domain&) = delete;
  Domain& operator=(const Domain&) = delete;

  uint32_t id() const;
  ConfigSource config_source() const;

  struct Handle;  // defined in participant.cc

 private:
  friend class Participant;
  std::shared_ptr<Handle> handle_;
};

struct ParticipantOptions {
  // Latency injection on every endpoint made from this participant (docs/LATENCY.md): its writers'
  // envelopes and its readers' samples pass through per-topic delay lines
  // (netsim/link_impairment.h, delayed_delivery.h). Empty: none (the default).
  netsim::LinkImpairment impairment;
  // Readers never receive what this participant's own writers wrote (Cyclone's ignore-local,
  // participant scope): a relay reads and writes the same topics on one domain.
  bool ignore_own_samples = false;
};

class Participant {
 public:
  Participant(const Domain& domain, std::string session, ParticipantOptions options = {});
  ~Participant();
  Participant(Participant&&) noexcept;
  Participant& operator=(Participant&&) noexcept;
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  const std::string& session() const;
  uint32_t domain_id() const;
  const ParticipantOptions& options() const;

  struct Impl;  // defined in participant.cc; shared with the endpoints created from it
  const std::shared_ptr<Impl>& impl() const { return impl_; }

 private:
  std::shared_ptr<Impl> impl_;
};

}  // namespace hvss::transport
