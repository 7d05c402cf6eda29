#pragma once
// `hvss-bench hertz`: a rigid sphere tool pressed quasi-statically into an elastic
// block (scenes/hertz_block.pbtxt), force against depth for each tissue model, held against
// Hertz's F = 4/3 E/(1 - nu^2) sqrt(R) d^(3/2) (Johnson, "Contact Mechanics", 1985, Ch. 4).
//
// The scene runs exactly as the server runs it (loop::Simulation: preprocessing, the scene's
// deformation and force methods, the tissue's implicit Euler steps at the scene's rate). For each
// depth d the tool centre is put at d below the undeformed top surface (plus R) and held until
// the block is at rest (the tool force stays within `rest_tolerance` relative over `rest_window`
// steps): quasi-static by waiting for rest, not a separate static solver.
// The force is what the block pushes back on the tool (the force method's output, along the
// surface normal +z). Depths are geometric, so the fitted exponent weighs them evenly.

#include "hvss/v1/scene.pb.h"

#include <nlohmann/json.hpp>

#include <string>
#include <utility>
#include <vector>

namespace hvss::bench {

struct HertzOptions {
  double min_depth_ratio = 0.01;  // d / R
  double max_depth_ratio = 0.1;
  int depths = 10;
  // At rest when the tool force over the last rest_window steps spans less than rest_tolerance
  // times its value. The window, not a per-step change: the inexact CG solves leave a force
  // noise of ~2e-5 relative step to step at rest, and the damped creep towards equilibrium
  // (time constant ~damping_s, ~12 steps) is judged over 0.1 s.
  double rest_tolerance = 1e-4;
  int rest_window = 25;
  int max_steps_per_depth = 3000;
};

struct HertzRun {
  std::string model;                               // "fem" | "mass_point"
  std::vector<std::pair<double, double>> samples;  // (depth m, force N)
  std::vector<int> steps;                          // server steps each depth took to settle
  bool settled = true;                             // every depth reached rest
  double rel_error = 0;                            // max_k |F_k / F_Hertz(d_k) - 1|
  double exponent = 0;                             // least-squares slope of log F against log d
  int nodes = 0, tetrahedra = 0;
  double cpu_s = 0;
};

struct HertzResult {
  double e = 0, nu = 0, r = 0;  // the block's E [Pa], nu, the tool radius [m]
  std::vector<HertzRun> runs;
};

// Hertz's force [N] for a rigid sphere of radius r [m] at depth d [m] in an elastic half-space.
double hertz_force(double e, double nu, double r, double d);

// The two fit figures of a force-depth curve against Hertz.
double max_relative_error(const std::vector<std::pair<double, double>>& samples, double e,
                          double nu, double r);
double fitted_exponent(const std::vector<std::pair<double, double>>& samples);

// Runs `scene` (its single deformable object is the block) once per tissue model.
HertzResult run_hertz(const v1::Scene& scene, const std::vector<v1::TissueModel>& models,
                      const HertzOptions& options);

// {"E":..,"nu":..,"R":..,"models":{"fem":{"samples":[[d,F],..],"rel_error":..,"exponent":..,
//  "settled":..,"steps":[..],"nodes":..,"tetrahedra":..,"cpu_s":..},"mass_point":{..}}}
nlohmann::json to_json(const HertzResult& result);
std::string format_table(const HertzResult& result);

}  // namespace hvss::bench
