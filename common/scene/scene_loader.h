#pragma once
// Reads a scene file (protobuf text format against proto/hvss/v1/scene.proto), fills defaults and
// validates every value. The returned scene has absolute mesh paths and no unset choices.

#include "common/scene/scene_error.h"
#include "hvss/v1/scene.pb.h"

#include <filesystem>
#include <string_view>

namespace hvss::scene {

// Reads and validates `file`; throws SceneError ("FILE:LINE:COL: ..." for syntax and unknown
// fields, "FILE: objects[1].material.density_kg_m3: must be > 0 (got 0)" for values).
v1::Scene load_scene(const std::filesystem::path& file);

// Same from memory; mesh paths resolve against `base_dir` and must exist.
v1::Scene parse_scene(std::string_view text, std::string_view source_name,
                      const std::filesystem::path& base_dir);

// The deadline per tissue sub-step of a validated scene [s] (scene.proto,
// solver.step_budget_fraction): that fraction of the server period, shared by its sub-steps;
// unset, kRealTimeBudgetFraction when `real_time` (the networked server) and none (0) offline.
inline constexpr double kRealTimeBudgetFraction = 0.75;
double step_budget_s(const v1::Scene& scene, bool real_time);

}  // namespace hvss::scene
