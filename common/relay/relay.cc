#include "common/relay/relay.h"

#include "common/netsim/link_impairment.h"
#include "common/transport/delayed_delivery.h"
#include "common/transport/participant.h"
#include "common/transport/raw_endpoint.h"

#include <atomic>
#include <stdexcept>
#include <vector>

namespace hvss::relay {

using netsim::DelayLineConfig;

using transport::DelayedDelivery;
using transport::EnvelopeHeader;
using transport::Kind;
using transport::Participant;
using transport::RawReader;
using transport::RawWriter;

namespace {

// One kind, one direction: reader on the source side -> line -> writer on the other side.
struct Leg {
  Leg(const Participant& from, const Participant& to, Kind kind, const DelayLineConfig& line)
      : writer(to, kind),
        delayed(line,
                [this](const EnvelopeHeader& h, std::span<const std::byte> p) {
                  const bool ok = writer.write(h, p) == transport::WriteStatus::kOk;
                  if (ok) forwarded.fetch_add(1, std::memory_order_relaxed);
                  return ok;
                }),
        reader(from, kind, [this](const EnvelopeHeader& h, int64_t, std::span<const std::byte> p) {
          received.fetch_add(1, std::memory_order_relaxed);
          delayed.submit(h, p);
        }) {}

  std::atomic<std::uint64_t> received{0}, forwarded{0};
  RawWriter writer;
  DelayedDelivery delayed;  // after the writer: its thread writes through it
  RawReader reader;         // last: destroyed first, so nothing is submitted to a dead line
};

DelayLineConfig pass_through() {
  DelayLineConfig c;
  c.capacity = 4096;
  return c;
}

}  // namespace

struct Relay::Impl {
  transport::Domain domain_a;
  std::optional<transport::Domain> domain_b;  // empty: both sides on domain_a
  Participant a, b;
  std::vector<std::unique_ptr<Leg>> legs;  // kind_index * 2 + direction

  explicit Impl(const RelayOptions& o)
      : domain_a(o.domain_a),
        domain_b(o.domain_b != o.domain_a ? std::optional<transport::Domain>(o.domain_b)
                                          : std::nullopt),
        a(domain_a, o.session_a, {.impairment = {}, .ignore_own_samples = true}),
        b(domain_b ? *domain_b : domain_a, o.session_b,
          {.impairment = {}, .ignore_own_samples = true}) {
    for (std::size_t i = 0; i < transport::kKindCount; ++i) {
      const Kind kind = static_cast<Kind>(i + 1);
      const bool reliable = transport::kind_info(kind).qos.reliable;
      const auto line = [&](const std::optional<DelayLineConfig>& c) {
        return for_topic(c ? *c : pass_through(), static_cast<std::uint32_t>(kind), reliable);
      };
      legs.push_back(std::make_unique<Leg>(a, b, kind, line(o.a_to_b)));
      legs.push_back(std::make_unique<Leg>(b, a, kind, line(o.b_to_a)));
    }
  }
};

Relay::Relay(const RelayOptions& options) {
  if (options.domain_a == options.domain_b && options.session_a == options.session_b)
    throw std::invalid_argument(
        "relay: side A and side B are the same domain and session; give them different domains "
        "or sessions");
  impl_ = std::make_unique<Impl>(options);
}

Relay::~Relay() = default;

RelayStats Relay::stats() const {
  RelayStats s;
  for (std::size_t i = 0; i < impl_->legs.size(); ++i) {
    const Leg& leg = *impl_->legs[i];
    const auto d = leg.delayed.stats();
    auto& out = s.by_kind[i / 2][i % 2];
    out.received = leg.received.load(std::memory_order_relaxed);
    out.forwarded = leg.forwarded.load(std::memory_order_relaxed);
    out.lost = d.line.lost;
    out.refused = d.line.refused;
    out.failed = d.failed;
  }
  return s;
}

}  // namespace hvss::relay
