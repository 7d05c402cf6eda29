#pragma once
// DDS Security (OMG DDS Security 1.1) with Cyclone 0.10's shipped plugins: builds the <Security>
// configuration fragment for one participant from a directory laid out by
// deploy/security/make_test_pki.sh (docs/SECURITY.md says how to fill one with real certificates):
//
//   DIR/identity_ca.pem      the identity CA's certificate (trust anchor for authentication)
//   DIR/cert.pem, key.pem    this participant's identity certificate and private key
//   DIR/permissions_ca.pem   the permissions CA's certificate (checks both signed documents)
//   DIR/governance.p7s       the domain governance, S/MIME-signed by the permissions CA
//   DIR/permissions.p7s      this participant's permissions, S/MIME-signed by the permissions CA
//
// The fragment is appended to the domain's configuration (DdsConfigOptions::extra_xml), so it
// rides on the embedded loopback config or on the CYCLONEDDS_URI one alike. Cyclone checks the
// documents when the participant is created (a bad signature, a subject that does not match the
// certificate or an expired validity make dds_create_participant fail) and again in the
// handshake with every remote participant.

#include <filesystem>
#include <string>
#include <vector>

namespace hvss::transport {

// File names inside a security directory, in the order listed above.
const std::vector<std::string>& security_file_names();

// Directory holding libdds_security_{auth,ac,crypto}.so (Debian: libddsc0debian's own folder,
// which is not on the loader's search path, so the plugins are named by absolute path).
std::filesystem::path security_plugin_dir();

// The <CycloneDDS><Domain Id="any"><Security>...</Security></Domain></CycloneDDS> fragment for
// `dir`. Throws std::runtime_error naming the missing file (or plugin) when one is absent, since
// Cyclone's own message for that case does not say which.
std::string security_config_xml(const std::filesystem::path& dir);

// An error of a process running with security: if it is a DDS entity creation failure (`what`
// holds "dds_create_", e.g. "dds_create_participant: Error"), says that DDS Security refused it
// and what it checks; other errors are returned as they are. Cyclone prints the precise
// reason (e.g. the S/MIME verification failure) to stderr just before.
std::string security_refusal(const std::string& what);

}  // namespace hvss::transport
