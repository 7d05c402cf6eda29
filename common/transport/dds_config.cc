#include "common/transport/dds_config.h"

#include <cstdlib>

namespace hvss::transport {
namespace {

// Kept byte-for-byte in deploy/cyclonedds/loopback.xml (dds_config_test compares them).
constexpr std::string_view kLoopbackXml = R"(<?xml version="1.0" encoding="UTF-8"?>
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>30</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
)";

}  // namespace

std::string_view loopback_config_xml() { return kLoopbackXml; }

DdsConfig resolve_dds_config(const DdsConfigOptions& options) {
  DdsConfig out;
  const char* env = std::getenv("CYCLONEDDS_URI");
  if (env != nullptr && *env != '\0') {
    out.source = ConfigSource::kEnvironment;
    out.config = env;
  } else {
    out.source = ConfigSource::kEmbeddedLoopback;
    out.config = std::string(kLoopbackXml);
  }
  // Cyclone merges a comma-separated list of files and XML fragments in order, later ones
  // overriding; fragments need a Domain element to apply to every domain id.
  if (options.external_domain_id) {
    out.config += ",<CycloneDDS><Domain Id=\"any\"><Discovery><ExternalDomainId>" +
                  std::to_string(*options.external_domain_id) +
                  "</ExternalDomainId></Discovery></Domain></CycloneDDS>";
  }
  if (!options.extra_xml.empty()) {
    out.config += ",";
    out.config += options.extra_xml;
  }
  return out;
}

const char* to_string(ConfigSource source) {
  switch (source) {
    case ConfigSource::kEmbeddedLoopback:
      return "embedded loopback";
    case ConfigSource::kEnvironment:
      return "CYCLONEDDS_URI";
  }
  return "?";
}

}  // namespace hvss::transport
