#pragma once
// Where a benchmark's figures came from, for its JSON: the source commit ("-dirty" when tracked
// files differed), the build (type, compiler, flags) and the machine (CPU model, cores). Every
// hvss-bench --json output carries it at the top level, so a file in docs/ names its origin.

#include <nlohmann/json.hpp>

#include <string>

namespace hvss::bench {

// {"commit": ..., "build": {"type", "compiler", "cxx_flags"[, "bullet"]},
//  "machine": {"cpu", "cores"}}
nlohmann::json provenance();

// `j` (an object) with the provenance keys added.
nlohmann::json with_provenance(nlohmann::json j);

// "model name" of /proc/cpuinfo, or "unknown".
std::string cpu_model();

}  // namespace hvss::bench
