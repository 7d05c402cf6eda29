#include "common/transport/security_config.h"

#include <stdexcept>
#include <system_error>

namespace hvss::transport {
namespace {

namespace fs = std::filesystem;

// Cyclone reads "file:" URIs with absolute paths (relative ones would depend on the working
// directory of whoever starts the process).
std::string file_uri(const fs::path& p) {
  return "file:" + fs::absolute(p).lexically_normal().string();
}

const fs::path& require(const fs::path& p, const char* what) {
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) {
    throw std::runtime_error("DDS security: " + std::string(what) + " " + p.string() +
                             " is missing (see docs/SECURITY.md for the directory layout)");
  }
  return p;
}

std::string library(const char* name, const char* init, const char* fini) {
  const fs::path lib = security_plugin_dir() / (std::string("lib") + name + ".so");
  require(lib, "plugin");
  return std::string("<Library path=\"") + lib.string() + "\" initFunction=\"" + init +
         "\" finalizeFunction=\"" + fini + "\"/>";
}

}  // namespace

const std::vector<std::string>& security_file_names() {
  static const std::vector<std::string> names{"identity_ca.pem", "cert.pem",
                                              "key.pem",         "permissions_ca.pem",
                                              "governance.p7s",  "permissions.p7s"};
  return names;
}

fs::path security_plugin_dir() { return HVSS_DDS_SECURITY_PLUGIN_DIR; }

std::string security_config_xml(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw std::runtime_error("DDS security: " + dir.string() + " is not a directory");
  }
  // Files first, then plugins: the first problem named is the one the user can fix.
  std::vector<std::string> f;
  for (const auto& name : security_file_names()) f.push_back(file_uri(require(dir / name, "file")));
  const std::string auth =
      library("dds_security_auth", "init_authentication", "finalize_authentication");
  const std::string ac =
      library("dds_security_ac", "init_access_control", "finalize_access_control");
  const std::string crypto = library("dds_security_crypto", "init_crypto", "finalize_crypto");
  return "<CycloneDDS><Domain Id=\"any\"><Security><Authentication>" + auth + "<IdentityCA>" +
         f[0] + "</IdentityCA><IdentityCertificate>" + f[1] + "</IdentityCertificate><PrivateKey>" +
         f[2] + "</PrivateKey></Authentication><AccessControl>" + ac + "<PermissionsCA>" + f[3] +
         "</PermissionsCA><Governance>" + f[4] + "</Governance><Permissions>" + f[5] +
         "</Permissions></AccessControl><Cryptographic>" + crypto +
         "</Cryptographic></Security></Domain></CycloneDDS>";
}

std::string security_refusal(const std::string& what) {
  // Only DDS entity creation is refused by security; other errors (a scene file...) stay as are.
  if (what.find("dds_create_") == std::string::npos) return what;
  return what +
         " - refused by DDS Security (Cyclone's reason is printed above): the identity must be "
         "signed by identity_ca.pem, governance.p7s and permissions.p7s by permissions_ca.pem, "
         "the permissions' subject must be cert.pem's and within its validity, and they must "
         "allow this domain, session (partition) and topic (docs/SECURITY.md)";
}

}  // namespace hvss::transport
