#include "bench/hvss_bench/provenance.h"

#include "hvss_build_info.h"

#include <fstream>
#include <string_view>
#include <thread>

namespace hvss::bench {

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) return line.substr(line.find_first_not_of(' ', colon + 1));
    }
  }
  return "unknown";
}

nlohmann::json provenance() {
  nlohmann::json build = {
      {"type", HVSS_BUILD_TYPE}, {"compiler", HVSS_CXX_COMPILER}, {"cxx_flags", HVSS_CXX_FLAGS}};
  if (constexpr std::string_view bullet = HVSS_BULLET_VERSION; !bullet.empty()) {
    build["bullet"] = std::string(bullet) + " (single precision)";
  }
  return {{"commit", HVSS_GIT_COMMIT},
          {"build", build},
          {"machine", {{"cpu", cpu_model()}, {"cores", std::thread::hardware_concurrency()}}}};
}

nlohmann::json with_provenance(nlohmann::json j) {
  j.update(provenance());
  return j;
}

}  // namespace hvss::bench
