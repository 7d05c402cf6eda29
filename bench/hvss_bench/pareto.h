#pragma once
// `hvss-bench pareto`: speed against accuracy. Every combination of deformation x force
// method x tissue model x mesh resolution x backtracking steps x server rate on the kidney scene's
// press_tumour path, each run measured for cost and for accuracy:
//   cost      server step wall time (median, p99) and thread CPU time (median, p99, and CPU
//             seconds per simulated second = the share of one core the configuration needs to
//             keep real time: comparable across server rates);
//   accuracy  force error and penetration against the converged reference (reference.h), Eq. 2
//             variance of the force at the 1 kHz device rate (zero-order hold, as table3's raw
//             row), and the Hertz error of the run's tissue tier from `hvss-bench hertz --json`
//             (per tier only: the Hertz block is not the kidney, so it does not vary with the
//             kidney's resolution or the methods).
// A server rate above the scene's runs one tissue step per server step (dt = period); the
// running system's stability guard stays on (guarded steps are counted). The Pareto front is
// taken over (CPU per simulated second, relative force error).

#include "bench/hvss_bench/reference.h"
#include "bench/hvss_bench/subcommand.h"
#include "hvss/v1/scene.pb.h"

#include <nlohmann/json.hpp>

#include <map>
#include <string>
#include <vector>

namespace hvss::bench {

struct ParetoCase {
  std::string deformation = "contact_surface";  // scene::deformation_methods() names
  std::string force = "insert_spring";          // scene::force_methods() names
  std::string model = "mass_point";             // scene::tissue_models() names
  std::string resolution = "1x";                // SceneVariant::resolution
  int backtracking_steps = 10;
  double server_rate_hz = 250;
  // The paper's configuration: contact surface + insert spring on mass points, the paper-sized
  // mesh, 10 bisection steps, the scene's 250 Hz.
  bool is_paper() const;
};

struct ParetoSpec {
  std::vector<std::string> deformations{"penalty", "contact_surface", "insert_spring"};
  std::vector<std::string> forces{"penalty", "deformable_model", "insert_spring"};
  std::vector<std::string> models{"mass_point", "fem"};
  std::vector<std::string> resolutions{"0.25x", "0.5x", "1x", "2x", "4x"};
  std::vector<int> backtracking{10};
  std::vector<double> rates{250};
};
// The product of the spec's axes, in that order (deformation outermost).
std::vector<ParetoCase> pareto_cases(const ParetoSpec& spec);

struct ParetoRun {
  ParetoCase c;
  int nodes = 0, tetrahedra = 0;
  long steps = 0;
  double step_us_median = 0, step_us_p99 = 0;  // wall
  double cpu_us_median = 0, cpu_us_p99 = 0;    // thread CPU per step
  double cpu_per_sim_s = 0;                    // thread CPU s per simulated s
  SeriesError error;                           // against the reference
  Eigen::Vector3d variance{0, 0, 0};           // Eq. 2 per axis, N^2, 1 kHz zero-order hold
  double hertz_error = 0;                      // the tier's max relative error (NaN: unknown)
  double peak_force_n = 0;
  long cg_iterations = 0;
  long guarded_steps = 0, non_finite_steps = 0;
  bool on_front = false;
  Series series;  // the run's force and penetration per step
};

// The Hertz error per tier name from `hvss-bench hertz --json` output (models.*.rel_error).
// Throws std::runtime_error naming the file when it cannot be read or parsed.
std::map<std::string, double> read_hertz_errors(const std::string& file);

// One run; its force and penetration series is kept in `series` for measure_against().
ParetoRun run_pareto_case(const v1::Scene& scene, const ParetoCase& c,
                          const std::map<std::string, double>& hertz_errors);
// Runs every case on `jobs` threads.
std::vector<ParetoRun> run_pareto(const v1::Scene& scene, const std::vector<ParetoCase>& cases,
                                  const std::map<std::string, double>& hertz_errors, int jobs);
// Fills every run's error against the reference and marks the front. The command reads the
// reference only after the runs, so a sweep may start while `hvss-bench reference` still runs.
void measure_against(std::vector<ParetoRun>& runs, const Series& reference);
void mark_front(std::vector<ParetoRun>& runs);

nlohmann::json to_json(const std::vector<ParetoRun>& runs);
void write_pareto_csv(const std::string& file, const std::vector<ParetoRun>& runs);
std::string format_pareto(const std::vector<ParetoRun>& runs);

// `hvss-bench pareto` with its options (the grid's axes, --jobs, --json, --csv).
Subcommand add_pareto_command(CLI::App& parent);

}  // namespace hvss::bench
