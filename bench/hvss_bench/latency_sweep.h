#pragma once
// `hvss-bench latency`: the closed loop of latency_loop.h over a sweep of one-way
// delay x jitter x loss for the three client strategies, with each run's force RMS error taken
// against the 0-ms run (no jitter, no loss) of the same strategy.

#include "bench/hvss_bench/latency_loop.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace hvss::bench {

struct SweepSpec {
  std::vector<Strategy> strategies{Strategy::naive, Strategy::local_model,
                                   Strategy::local_model_guard};
  std::vector<double> delays_ms{0, 5, 10, 20, 50, 100, 200};
  std::vector<double> jitter_fractions{0, 0.2};  // jitter sigma as a fraction of the delay
  std::vector<double> losses{0, 0.05};
};

// Every (strategy, delay, jitter, loss), the 0-ms reference first per strategy; a zero delay
// gets no jitter (a fraction of 0 is 0, so its jitter cases would repeat it).
std::vector<LatencyCase> sweep_cases(const SweepSpec& spec);

// Runs the cases on `jobs` threads (each run owns its simulation; the meshes are shared
// read-only) and fills rms_error_rel against the 0-ms, no-jitter, no-loss run of each strategy
// (which is run even if `cases` lacks it). Results come back in the order of `cases`.
std::vector<LatencyRun> run_sweep(const v1::Scene& scene, const std::vector<LatencyCase>& cases,
                                  const LatencyOptions& options, int jobs);

// {"runs":[{"strategy","delay_ms","jitter_ms","loss","stable","reason","rms_error_rel",
//           "rms_error_contact_rel","variance":[x,y,z],"energy_j","min_energy_j",
//           "peak_force_n"}, ...]}
nlohmann::ordered_json to_json(const std::vector<LatencyRun>& runs);
// The same columns (variance as variance_x/y/z), then the diagnostics.
void write_csv(const std::filesystem::path& file, const std::vector<LatencyRun>& runs);
std::string format_table(const std::vector<LatencyRun>& runs);
// Per run with a kept trace (LatencyOptions::keep_trace): PREFIX<strategy>_<delay>ms_<jitter>ms_
// <loss>.csv (the client's servo trace, client/servo/trace_writer.h columns) and the same name
// with _server.csv (one row per server step). Returns the files written.
std::vector<std::filesystem::path> write_traces(const std::string& prefix,
                                                const std::vector<LatencyRun>& runs);

}  // namespace hvss::bench
