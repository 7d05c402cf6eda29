// hvss-bench: the project's experiments, one subcommand each.
//   table3   the paper's Table III (force variance per method, map, smooth; penetration)
//   latency  the closed loop under one-way delay x jitter x loss, three client strategies
//   hertz    sphere pressed into a block, force-depth per tissue model against Hertz
//   stability where each method fails (stiffness x time step x tool speed), Table I
//   reference the kidney scene's converged reference (finest mesh, smallest dt)
//   pareto   speed against accuracy over methods x tier x mesh x backtracking x rate
//   scaling  step time against mesh size, tissue and collision apart
//   sleep    region sleeping's step time against the disturbed region, and its force
//            error
//   peer     the same press in Bullet's soft bodies and hvss's two tiers, cost, force and
//            penetration (built with Bullet only)

#include "bench/hvss_bench/hertz.h"
#include "bench/hvss_bench/latency_sweep.h"
#include "bench/hvss_bench/pareto.h"
#include "bench/hvss_bench/provenance.h"
#ifdef HVSS_WITH_BULLET
#include "bench/hvss_bench/peer.h"
#endif
#include "bench/hvss_bench/reference.h"
#include "bench/hvss_bench/scaling.h"
#include "bench/hvss_bench/sleep_region.h"
#include "bench/hvss_bench/stability.h"
#include "bench/hvss_bench/table3.h"
#include "common/cli/command_line.h"
#include "common/scene/method_names.h"
#include "common/scene/scene_loader.h"

#include <spdlog/spdlog.h>

#include <filesystem>
#include <iostream>
#include <vector>

int main(int argc, char** argv) {
  CLI::App app{"hvss-bench: experiments on the hybrid collision response", "hvss-bench"};
  app.require_subcommand(1);
  std::string log_level = "info";
  hvss::cli::add_log_level(app, log_level);

  std::string scene_file = std::string(HVSS_SOURCE_DIR) + "/scenes/kidney_tumor.pbtxt";
  std::string deformation = "contact_surface";
  bool json = false;
  hvss::bench::Table3Options t3;
  auto* table3 = app.add_subcommand("table3", "The paper's Table III on the press_tumour path");
  table3->add_option("--scene", scene_file, "Scene file")->capture_default_str();
  table3->add_option("--deformation", deformation, "Deformation method of the force runs")
      ->check(CLI::IsMember(hvss::scene::deformation_methods()))
      ->capture_default_str();
  table3->add_option("--smooth-steps", t3.smooth_steps, "Algorithm II stepAmount (haptic ticks)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  table3->add_option("--force-threshold", t3.force_threshold, "Map step forceThreshold (N)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  table3->add_flag("--json", json, "Print one JSON object instead of the table");
  table3->fallthrough();  // --log-level after the subcommand

  hvss::bench::SweepSpec sweep;
  hvss::bench::LatencyOptions lat;
  std::vector<std::string> strategies{"naive", "local_model", "local_model_guard"};
  std::string csv_file;
  bool no_map = false;
  int jobs = 1;
  auto* latency = app.add_subcommand(
      "latency",
      "Closed loop (simulated PHANToM + hand, servo tick, delay lines, server step) "
      "on press_tumour under delay x jitter x loss, in-process on a virtual clock");
  latency->add_option("--scene", scene_file, "Scene file")->capture_default_str();
  latency->add_option("--strategies", strategies, "naive, local_model, local_model_guard")
      ->check(CLI::IsMember({"naive", "local_model", "local_model_guard"}))
      ->capture_default_str();
  latency->add_option("--delays", sweep.delays_ms, "One-way delays, ms (each direction)")
      ->check(CLI::Range(0.0, 10000.0))
      ->capture_default_str();
  latency
      ->add_option("--jitter", sweep.jitter_fractions,
                   "Jitter sigma as fractions of the delay (uniform, FIFO)")
      ->check(CLI::Range(0.0, 0.5))
      ->capture_default_str();
  latency->add_option("--loss", sweep.losses, "Gilbert-Elliott loss rates, each direction")
      ->check(CLI::Range(0.0, 0.9))
      ->capture_default_str();
  latency->add_option("--burst", lat.loss_burst_messages, "Mean loss burst length (messages)")
      ->check(CLI::Range(1.0, 1000.0))
      ->capture_default_str();
  latency->add_option("--start", lat.start_s, "Start time on the press_tumour path (s)")
      ->check(CLI::Range(0.0, 4.9))
      ->capture_default_str();
  latency
      ->add_option("--duration", lat.duration_s,
                   "Run length (s) from --start; 0: to the end of the path (quick runs: "
                   "--start 1.3 --duration 1.5)")
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  latency
      ->add_option("--fade-ticks", lat.model_fade_ticks,
                   "Local model cross-fade, servo ticks (0: the client's default)")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  latency
      ->add_option("--common-force-follow", lat.common_force_follow_s,
                   "Time constant (s) of the map's commonForce follower (-1: the client's "
                   "default, 0: none)")
      ->check(CLI::Range(-1.0, 10.0))
      ->capture_default_str();
  latency
      ->add_option("--common-force-hysteresis", lat.common_force_hysteresis,
                   "Mode hysteresis of the commonForce estimate (>= 1; 0: the client's default)")
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  latency->add_option("--stiffness", lat.stiffness_source, "Local model stiffness source")
      ->check(CLI::IsMember({"method", "secant", "bounded"}))
      ->capture_default_str();
  bool no_stiffness_limit = false;
  latency->add_flag("--no-stiffness-limit", no_stiffness_limit,
                    "Render the local model's stiffness unlimited by the map's gain");
  latency->add_flag("--no-map", no_map, "Render forces unscaled (no map step)");
  latency->add_option("--seed", lat.seed, "Seed of the delay lines")->capture_default_str();
  latency->add_option("--jobs", jobs, "Runs in parallel (threads)")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  latency->add_flag("--json", json, "Print one JSON object {\"runs\":[...]} instead of the table");
  latency->add_option("--csv", csv_file, "Also write the table as CSV to this file");
  std::string trace_prefix;
  latency->add_option("--trace-prefix", trace_prefix,
                      "Also write every run's servo trace and server steps as CSV files named "
                      "PREFIX<strategy>_<delay>ms_<jitter>ms_<loss>[_server].csv");
  latency->fallthrough();

  std::string hertz_scene = std::string(HVSS_SOURCE_DIR) + "/scenes/hertz_block.pbtxt";
  std::vector<std::string> hertz_models{"fem", "mass_point"};
  hvss::bench::HertzOptions hz;
  auto* hertz = app.add_subcommand(
      "hertz",
      "Rigid sphere pressed quasi-statically into an elastic block: force against depth per "
      "tissue model, against Hertz (docs/RESULTS.md)");
  hertz->add_option("--scene", hertz_scene, "Scene file (one deformable object: the block)")
      ->capture_default_str();
  hertz->add_option("--models", hertz_models, "Tissue models: fem, mass_point")
      ->check(CLI::IsMember({"fem", "mass_point"}))
      ->capture_default_str();
  hertz->add_option("--depths", hz.depths, "Number of depths (geometric from min to max ratio)")
      ->check(CLI::Range(2, 100))
      ->capture_default_str();
  hertz->add_option("--min-ratio", hz.min_depth_ratio, "Smallest depth / tool radius")
      ->check(CLI::Range(1e-4, 0.5))
      ->capture_default_str();
  hertz->add_option("--max-ratio", hz.max_depth_ratio, "Largest depth / tool radius")
      ->check(CLI::Range(1e-4, 0.5))
      ->capture_default_str();
  hertz
      ->add_option("--rest-tolerance", hz.rest_tolerance,
                   "At rest when the tool force spans less than this, relative, over the window")
      ->check(CLI::Range(1e-12, 1e-2))
      ->capture_default_str();
  std::string hertz_mesh;
  hertz->add_option("--mesh", hertz_mesh, "Replace the block's mesh (e.g. a convergence study)")
      ->check(CLI::ExistingFile);
  hertz->add_option("--rest-window", hz.rest_window, "Steps over which rest is judged")
      ->check(CLI::Range(2, 10000))
      ->capture_default_str();
  hertz->add_option("--max-steps", hz.max_steps_per_depth, "Cap of server steps per depth")
      ->check(CLI::Range(10, 1000000))
      ->capture_default_str();
  hertz->add_flag("--json", json, "Print one JSON object instead of the table");
  hertz->fallthrough();
  hvss::bench::StabilitySpec stab;
  std::vector<double> verlet_dts, implicit_dts{0.004, 0.001};
  std::string stability_csv;
  int stability_jobs = 1;
  auto* stability = app.add_subcommand(
      "stability",
      "Where each method fails: contact stiffness x integrator/time step x tool speed on "
      "press_tumour, the server's guard off (bench/hvss_bench/stability.h)");
  stability->add_option("--scene", scene_file, "Scene file")->capture_default_str();
  stability->add_option("--methods", stab.methods, "penalty, contact_surface, insert_spring, paper")
      ->check(CLI::IsMember({"penalty", "contact_surface", "insert_spring", "paper"}))
      ->capture_default_str();
  stability->add_option("--stiffness", stab.stiffness_scales, "Contact stiffness scales")
      ->check(CLI::Range(1e-3, 1e4))
      ->capture_default_str();
  stability->add_option("--implicit-dt", implicit_dts, "Implicit Euler tissue steps, s")
      ->check(CLI::Range(1e-6, 0.1))
      ->capture_default_str();
  stability
      ->add_option("--verlet-dt", verlet_dts,
                   "Verlet tissue steps, s (default none: see stability.h)")
      ->check(CLI::Range(0.0, 0.1))
      ->capture_default_str();
  stability->add_option("--speeds", stab.speeds, "Tool speed factors (the path run faster)")
      ->check(CLI::Range(0.1, 20.0))
      ->capture_default_str();
  stability->add_option("--jobs", stability_jobs, "Runs in parallel (threads)")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  stability->add_flag("--json", json, "Print one JSON object {\"runs\":[...]}");
  stability->add_option("--csv", stability_csv, "Also write the runs as CSV to this file");
  stability->fallthrough();

  std::vector<hvss::bench::Subcommand> experiments = {
      hvss::bench::add_reference_command(app), hvss::bench::add_pareto_command(app),
      hvss::bench::add_scaling_command(app), hvss::bench::add_sleep_command(app)};
#ifdef HVSS_WITH_BULLET
  experiments.push_back(hvss::bench::add_peer_command(app));
#endif

  if (auto code = hvss::cli::parse(app, argc, argv, log_level)) return *code;
  try {
    for (const auto& e : experiments) {
      if (*e.app) e.run();
    }
    if (*table3) {
      const auto scene = hvss::scene::load_scene(scene_file);
      t3.deformation = hvss::scene::deformation_methods().at(deformation);
      const auto result = hvss::bench::table3(scene, t3);
      std::cout << (json ? hvss::bench::with_provenance(result).dump() + "\n"
                         : hvss::bench::format_table3(result));
    }
    if (*latency) {
      const auto scene = hvss::scene::load_scene(scene_file);
      sweep.strategies.clear();
      for (const auto& s : strategies)
        sweep.strategies.push_back(hvss::bench::strategy_from_string(s));
      lat.map = !no_map;
      lat.limit_rendered_stiffness = !no_stiffness_limit;
      lat.keep_trace = !trace_prefix.empty();
      const auto runs = hvss::bench::run_sweep(scene, hvss::bench::sweep_cases(sweep), lat, jobs);
      if (!csv_file.empty()) hvss::bench::write_csv(csv_file, runs);
      if (!trace_prefix.empty()) hvss::bench::write_traces(trace_prefix, runs);
      std::cout << (json ? hvss::bench::with_provenance(hvss::bench::to_json(runs)).dump() + "\n"
                         : hvss::bench::format_table(runs));
    }
    if (*hertz) {
      auto scene = hvss::scene::load_scene(hertz_scene);
      if (!hertz_mesh.empty()) {
        scene.mutable_objects(0)->set_mesh(std::filesystem::absolute(hertz_mesh).string());
      }
      std::vector<hvss::v1::TissueModel> models;
      for (const auto& m : hertz_models) models.push_back(hvss::scene::tissue_models().at(m));
      const auto result = hvss::bench::run_hertz(scene, models, hz);
      std::cout << (json ? hvss::bench::with_provenance(hvss::bench::to_json(result)).dump() + "\n"
                         : hvss::bench::format_table(result));
    }
    if (*stability) {
      const auto scene = hvss::scene::load_scene(scene_file);
      stab.steps.clear();
      for (double dt : implicit_dts) stab.steps.emplace_back(hvss::v1::IMPLICIT_EULER, dt);
      for (double dt : verlet_dts) {
        if (dt > 0) stab.steps.emplace_back(hvss::v1::VERLET, dt);
      }
      const auto runs = hvss::bench::run_stability_sweep(scene, hvss::bench::stability_cases(stab),
                                                         stability_jobs);
      if (!stability_csv.empty()) hvss::bench::write_stability_csv(stability_csv, runs);
      std::cout << (json ? hvss::bench::with_provenance(hvss::bench::to_json(runs)).dump() + "\n"
                         : hvss::bench::format_stability(runs));
    }
    return 0;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}
