#pragma once
// The programs' JSON outputs (--summary-json, --final-mesh, --mesh-out): pretty-printed, one
// trailing newline, and a clear error when the file cannot be written.

#include <nlohmann/json.hpp>

#include <string>

namespace hvss::cli {

// Throws std::runtime_error("<file>: cannot write").
void write_json(const std::string& file, const nlohmann::json& j);

}  // namespace hvss::cli
