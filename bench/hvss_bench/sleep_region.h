#pragma once
// `hvss-bench sleep` ("model no more than the scene needs"): what region sleeping
// (server/tissue/active_region.h) saves and what it costs in force.
//
// Two scenes, each run with sleeping off and with each threshold setting:
// - the Hertz block (scenes/hertz_block.pbtxt, mass points here): a sphere tool of radius r pressed
//   to depth 0.1 r and back (0.25 s down, 0.25 s held, 0.25 s up, 0.25 s clear), for several r,
//   so the disturbed region grows with r: step time (thread CPU) against the awake nodes;
// - the kidney scene on its press_tumour path (the paper's methods): the scene's real-time factor
//   and the tool force.
// The force error is the tool force with sleeping minus without, step by step. It is held against
// the Eq. 2 smoothing level (docs/RESULTS.md, Table III, "insert spring + map +
// smooth": Eq. 2, common/haptics/force_variance.h, of the device force after map + smooth) like
// for like: the error the device receives, i.e. the difference of the two runs' forces after the
// same 1 kHz replay with map + smooth (haptic_replay.h), against that level measured on the
// reference run itself. Eq. 2 of the raw error on the zero-order-hold replay is reported too.
// The setting "perturbed" (sleeping off, the CG tolerance 1 % tighter) is the control: how far
// any perturbation of the solve moves the paper's path-sensitive methods (springs slip and
// re-insert), so that sleeping's share of the error can be told from the scene's own.

#include "bench/hvss_bench/subcommand.h"
#include "hvss/v1/scene.pb.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace hvss::bench {

struct SleepSetting {
  std::string name;  // "off", "default", "loose", ...
  bool sleeping = true;
  double velocity = 1e-6, force = 1e-6;  // thresholds [m/s], [N]
  double cg_tolerance_scale = 1;         // times the scene's CG tolerance
};

struct SleepRunResult {
  std::string scene, setting;
  double tool_radius = 0;                // m
  int nodes = 0;                         // free nodes
  double awake_mean = 0, awake_max = 0;  // free nodes integrated per step, over the contact steps
  double step_us_median = 0, step_us_p99 = 0;  // thread CPU per server step, contact steps
  double cpu_s = 0, realtime_factor = 0;       // whole run
  double peak_force = 0;                       // N
  double force_error_max = 0;                  // max |F - F_off| [N]
  double force_error_rms = 0;
  double error_eq2_z = 0;  // Eq. 2 of (F - F_off)_z on the 1 kHz zero-order-hold replay [N^2]
  // Eq. 2 (z) of the difference of the device forces after map + smooth, and of the reference
  // run's own device force after map + smooth (the smoothing level) [N^2].
  double error_eq2_z_smoothed = 0, smoothing_level_z = 0;
  int retries = 0;  // steps redone by the wake front's active-set iteration
};

struct SleepOptions {
  std::vector<double> radii{0.0025, 0.005, 0.01, 0.02};
  double depth_ratio = 0.1;
  std::vector<SleepSetting> settings{{"off", false},
                                     {"default", true, 1e-6, 1e-6},
                                     {"loose", true, 1e-4, 1e-4},
                                     {"perturbed", false, 1e-6, 1e-6, 0.99}};
  bool kidney = true, block = true;
};

std::vector<SleepRunResult> run_sleep_bench(const v1::Scene& block_scene,
                                            const v1::Scene& kidney_scene,
                                            const SleepOptions& options);
void write_sleep_csv(const std::string& file, const std::vector<SleepRunResult>& runs);
nlohmann::json to_json(const std::vector<SleepRunResult>& runs);
std::string format_sleep(const std::vector<SleepRunResult>& runs);

// Registers `hvss-bench sleep` with its options.
Subcommand add_sleep_command(CLI::App& parent);

}  // namespace hvss::bench
