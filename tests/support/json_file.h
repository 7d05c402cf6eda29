#pragma once
// A program's JSON output (summaries, meshes) as read by the tests: null when the file is
// missing, a discarded value when it does not parse -- so `is_object()` is the one check.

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
