#pragma once
// `hvss-bench table3`: the paper's Table III on our system. Per axis, Eq. 2 variance of the
// response force of each force-feedback method (raw), after the map step only, and after map +
// smooth for the paper's system; plus the penetration each deformation method leaves.

#include "hvss/v1/scene.pb.h"

#include <nlohmann/json.hpp>

namespace hvss::bench {

struct Table3Options {
  // Deformation of the deformable-model and insert-spring runs (the paper's); the penalty force
  // always runs with penalty deformation.
  v1::DeformationMethod deformation = v1::DEFORMATION_CONTACT_SURFACE;
  double haptic_rate_hz = 1000;
  double force_threshold = 2.0;  // N, the paper's map range
  int smooth_steps = 64;         // Algorithm II stepAmount (ticks)
};

// Runs the scene (4 or 5 offline runs of press_tumour) and returns the table as the JSON object
// documented in docs/RESULTS.md.
nlohmann::json table3(const v1::Scene& scene, const Table3Options& options);

// The same laid out like the paper's Table III.
std::string format_table3(const nlohmann::json& table);

}  // namespace hvss::bench
