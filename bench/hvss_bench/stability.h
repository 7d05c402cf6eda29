#pragma once
// hvss-bench stability: where each collision response method fails, measured instead of
// asserted (the paper's Table I: "stability bad / moderate / good").
//
// One run = the kidney scene on the press_tumour path with one method pair, one integrator and
// tissue step, one contact-stiffness scale and one tool speed, with the running system's guard
// (loop/stability_guard.h) OFF, so what is charted is the bare method. A run fails, with the first
// reason found, when
//   non_finite        a NaN/Inf appeared in the tissue or the force;
//   blow_up           a tissue node moved faster than 2 m/s (energy growth: a hand-driven tool
//                     moves tissue at cm/s);
//   force_bound       the tool force exceeded 20 N (2.5 x the device's peak);
//   penetration       the tool sank deeper than half its radius into the tissue;
//   oscillation       the force jumped by more than max(0.1 N, 25 % of its peak) between two
//                     steps at least 5 times (chatter the smoothing cannot hide);
//   not_settled       the tissue still had kinetic energy > 1e-6 J after 1 s at the path's end
//                     (the path, run `speed` times faster, then 1 s held at its last point).
// The stiffness axis scales the method's own contact stiffness: the penalty k (penalty
// deformation) or the insert-spring k (insert-spring deformation); the contact surface has no
// contact stiffness of its own (it places the nodes), so its axis scales the tissue's Young's
// modulus instead.

#include "hvss/v1/scene.pb.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace hvss::bench {

struct StabilityCase {
  std::string method;  // "penalty", "contact_surface", "insert_spring", "paper" (CS + IS)
  v1::DeformationMethod deformation = v1::DEFORMATION_PENALTY;
  v1::ForceMethod force = v1::FORCE_PENALTY;
  v1::Integrator integrator = v1::IMPLICIT_EULER;
  double dt_s = 0.004;         // tissue step
  double stiffness_scale = 1;  // see the header comment
  double speed = 1;            // the path is run this many times faster
};

struct StabilityRun {
  StabilityCase c;
  bool stable = true;
  std::string reason;  // empty when stable
  double fail_time_s = 0;
  double peak_force_n = 0;
  double max_penetration_m = 0;
  double max_node_speed = 0;
  double final_kinetic_j = 0;
  long steps = 0;
  double cpu_ms = 0;
  long guarded_steps = 0;  // with the guard on: steps it subdivided or restored
  // The model's own estimate of the largest stable explicit step at rest
  // (MassPointModel::explicit_step_limit_estimate), s.
  double explicit_step_limit_s = 0;
};

struct StabilitySpec {
  std::vector<std::string> methods{"penalty", "contact_surface", "insert_spring", "paper"};
  std::vector<double> stiffness_scales{0.25, 1, 4, 16};
  // (integrator, dt): implicit Euler at the scene's 4 ms and at 1 ms. No Verlet by default: the
  // kidney's stable explicit step is ~0.9 us (explicit_step_limit_s), 4500 sub-steps per server
  // step, so every practical Verlet step fails at once (hvss-bench stability --verlet-dt 1e-4).
  std::vector<std::pair<v1::Integrator, double>> steps{{v1::IMPLICIT_EULER, 0.004},
                                                       {v1::IMPLICIT_EULER, 0.001}};
  std::vector<double> speeds{1, 3};
};

std::vector<StabilityCase> stability_cases(const StabilitySpec& spec);
// Throws std::invalid_argument for an unknown method name.
StabilityCase method_case(const std::string& method);

// `guard`: run with the server's stability guard on (the running system) instead of off.
// `end_s`: stop after this much time (0: the whole path and the 1 s settling hold).
StabilityRun run_stability(const v1::Scene& scene, const StabilityCase& c, bool guard = false,
                           double end_s = 0);
std::vector<StabilityRun> run_stability_sweep(const v1::Scene& scene,
                                              const std::vector<StabilityCase>& cases, int jobs);

nlohmann::json to_json(const std::vector<StabilityRun>& runs);
void write_stability_csv(const std::string& file, const std::vector<StabilityRun>& runs);
std::string format_stability(const std::vector<StabilityRun>& runs);

}  // namespace hvss::bench
