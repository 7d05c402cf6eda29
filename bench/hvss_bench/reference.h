#pragma once
// The converged reference of the kidney scene: the press_tumour path on the finest
// resampled mesh with the smallest time step, against which the coarser configurations' tool force
// and penetration are measured (hvss-bench pareto).
//
// What "the right force" is: the tissue's reaction on a rigid sphere pressed into it. The reference
// runs the corotational FEM tier (it converges to the continuum: docs/RESULTS.md, Hertz) with
// penalty deformation + penalty force at 4 x the scene's per-point stiffness: the configuration
// `hvss-bench hertz` validates against Hertz (there the contact is effectively hard), and the
// smoothest force of Table III. Contact surface + deformable-model force (no penetration by
// construction) does not converge: its force is dominated by the hold's
// engage/release jumps, which change with every mesh and step (docs/RESULTS.md). Levels of a
// study run at server rate = 1 / dt, one tissue step per server step, so the tool's path is
// sampled as finely as the tissue is stepped.
//
// Convergence is shown the usual way: every level's error against the finest, and the error of
// the second-finest level much smaller than that of the coarse ones.

#include "bench/hvss_bench/subcommand.h"
#include "hvss/v1/scene.pb.h"

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace hvss::bench {

struct SeriesSample {
  double time_s = 0;  // end of the step
  Eigen::Vector3d force{0, 0, 0};
  double penetration_m = 0;
};
using Series = std::vector<SeriesSample>;

// A run's force and penetration against a reference, the reference linearly interpolated at the
// run's sample times (runs at other rates compare directly). Force error e_i = |F_i - F_ref(t_i)|.
struct SeriesError {
  double force_rms_n = 0;        // sqrt(mean e_i^2)
  double force_relative = 0;     // force_rms_n / sqrt(mean |F_ref(t_i)|^2)
  double force_max_n = 0;        // max e_i
  double penetration_max_m = 0;  // the run's own (the reference's is ~0: see above)
  double penetration_rms_m = 0;  // over the run's samples with penetration > 0
};
// Throws std::invalid_argument when the reference is empty or not increasing in time.
SeriesError compare(std::span<const SeriesSample> run, std::span<const SeriesSample> reference);

struct ReferenceLevel {
  std::string resolution;  // SceneVariant::resolution
  double dt_s = 0;         // tissue step = server period
};

struct ReferenceSpec {
  v1::TissueModel model = v1::COROTATIONAL_FEM;
  v1::DeformationMethod deformation = v1::DEFORMATION_PENALTY;
  v1::ForceMethod force = v1::FORCE_PENALTY;
  double penalty_stiffness_scale = 4;  // inside the penalty's stable envelope (RESULTS.md)
  std::vector<std::string> resolutions{"0.25x", "0.5x", "1x", "2x", "4x"};  // coarse to fine
  std::vector<double> dts{0.004, 0.002, 0.001, 0.0005};                     // coarse to fine
};

// Every resolution at the smallest dt, then every other dt at the finest resolution; the last
// level is the reference (finest mesh, smallest dt).
std::vector<ReferenceLevel> convergence_levels(const ReferenceSpec& spec);

struct LevelRun {
  ReferenceLevel level;
  Series series;
  int nodes = 0, tetrahedra = 0;
  double cpu_s = 0;
};
LevelRun run_level(const v1::Scene& scene, const ReferenceSpec& spec, const ReferenceLevel& level);

// Runs the study (`jobs` threads) and returns its levels (in convergence_levels' order).
std::vector<LevelRun> run_convergence(const v1::Scene& scene, const ReferenceSpec& spec, int jobs);

// {"reference":{..level..},"levels":[{"resolution","dt_s","nodes","tetrahedra","cpu_s",
//  "vs_reference":{SeriesError},"vs_next_finer":{SeriesError}|null}, ..]}. vs_next_finer: against
// the next finer level of the same axis (resolution at the smallest dt, or dt at the finest mesh).
nlohmann::json convergence_json(const std::vector<LevelRun>& levels);
std::string format_convergence(const nlohmann::json& study);

// CSV "time_s,force_x_n,force_y_n,force_z_n,penetration_m", '#' comment lines first (what made
// it). `every`: keep one sample in `every` (a smaller file; the comparison interpolates).
void write_series_csv(const std::filesystem::path& file, std::span<const SeriesSample> series,
                      const std::string& comment, int every = 1);
// Reads what write_series_csv wrote; throws std::runtime_error naming the file, line and field.
Series read_series_csv(const std::filesystem::path& file);

// `hvss-bench reference`: runs the study, prints it (or --json), writes the reference's CSV.
Subcommand add_reference_command(CLI::App& parent);

}  // namespace hvss::bench
