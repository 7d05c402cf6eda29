#pragma once
// Which Cyclone DDS configuration a domain is created with.
//
// Rule: if CYCLONEDDS_URI is set and non-empty it is honoured as given (a user or deployment named
// a config, e.g. deploy/cyclonedds/lan.xml); otherwise the embedded loopback config below is used.
// Cyclone's built-in default is never used: on the project's machines it would pick eth0 and send
// discovery traffic off the machine. (dds_create_domain() with NULL or "" means "built-in
// default", so a config string is always passed.)
//
// The embedded config is the same as deploy/cyclonedds/loopback.xml (a test checks they agree).

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace hvss::transport {

// Interface lo, AllowMulticast false (lo has no MULTICAST flag), ParticipantIndex auto (required
// once multicast is off, or processes never find each other), MaxAutoParticipantIndex 30 (the
// default 9 caps a domain at 10 processes per host), unicast peer 127.0.0.1.
std::string_view loopback_config_xml();

enum class ConfigSource { kEmbeddedLoopback, kEnvironment };

struct DdsConfig {
  ConfigSource source = ConfigSource::kEmbeddedLoopback;
  std::string config;  // what is passed to dds_create_domain(): XML and/or file:// URIs
};

struct DdsConfigOptions {
  // Makes this domain appear on the wire as another domain id (Cyclone's
  // Discovery/ExternalDomainId). Lets one process hold two domains that talk to each other over
  // the real UDP loopback path, as two processes would (tests, relays). Appended as an XML
  // fragment, so it also applies on top of CYCLONEDDS_URI.
  std::optional<uint32_t> external_domain_id;
  // Extra XML fragments appended (e.g. tracing in a diagnostics run).
  std::string extra_xml;
};

// Resolves the rule above from the current environment.
DdsConfig resolve_dds_config(const DdsConfigOptions& options = {});

const char* to_string(ConfigSource source);

}  // namespace hvss::transport
