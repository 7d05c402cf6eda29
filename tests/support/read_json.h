#pragma once
// The JSON summaries the programs write (--summary-json, --final-mesh, --mesh-out), for the
// integration tests: null when the file is missing, a discarded value when it does not parse.

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

namespace hvss::testing {

inline nlohmann::json read_json(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) return nullptr;
  return nlohmann::json::parse(in, nullptr, false);
}

}  // namespace hvss::testing
