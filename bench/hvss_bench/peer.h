#pragma once
// `hvss-bench peer`: hvss's two tissue tiers beside Bullet's soft bodies (FEM at a CG cap and
// converged, and the classic position-based body) on one press of one SOFA mesh, each run after
// the other on the calling thread, so each one's thread CPU time is its own. The body is built as
// hvss-bench scaling builds a foreign mesh (scaling.h: the kidney's size, material and tool, its
// lowest 15 % fixed); the press is peer_body.h's. Reported per run: CPU s per simulated s, the
// force at the hold (hvss: its force method; Bullet FEM: the support reaction; classic: contact
// impulses / dt) and the sphere's penetration, measured alike on every solver's nodes. What is
// compared and why: docs/PERFORMANCE.md, "A peer: Bullet on the same press".

#include "bench/hvss_bench/bullet_peer.h"
#include "bench/hvss_bench/peer_body.h"
#include "bench/hvss_bench/subcommand.h"
#include "hvss/v1/scene.pb.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace hvss::bench {

struct PeerOptions {
  std::string mesh;      // the body's mesh file
  double depth = 0.005;  // m into the surface
  PressTiming timing;
  BulletPeerOptions bullet;
  bool converged = true;  // also run Bullet's FEM at its own iteration cap
  int repeats = 3;        // runs of every solver; its CPU figures are the median run's
  int series_every = 5;   // steps between two samples of the JSON series
};

struct PeerRun {
  std::string name;          // bullet_deformable, ..., hvss_fem
  std::string solver;        // what ran, in a line
  std::string force_source;  // how force_z is measured
  PeerRecord record;
  double simulated_s = 0, cpu_s = 0;
  double cpu_per_sim_s = 0;                   // thread CPU s per simulated s, whole press
  double contact_cpu_per_sim_s = 0;           // over the steps from touch to release
  std::vector<double> cpu_per_sim_s_repeats;  // every repeat's, in the order they ran
  double hold_force_n = 0;                    // mean force_z over the hold window
  double hold_reaction_n = 0;                 // mean reaction_z there (NaN: none)
  double penetration_max_m = 0;
  double penetration_hold_m = 0;
};

struct PeerResult {
  std::string mesh;
  int nodes = 0, tetrahedra = 0, surface_triangles = 0, fixed_nodes = 0;
  double mesh_scale = 0;
  PeerMaterial material;
  double tool_radius = 0, depth = 0, dt = 0;
  PressTiming timing;
  int cg_iterations = 0;
  std::vector<PeerRun> runs;
};

// Means, maxima and CPU figures of a run's steps (the windows from `timing`).
void summarise(PeerRun& run, const PressTiming& timing, double dt);

// The body of the press from the kidney scene `base` and options.mesh, and every run on it.
PeerResult run_peer(const v1::Scene& base, const PeerOptions& options);

// bullet_deformable's CPU per simulated second / hvss_fem's (NaN when either did not run).
double floor_ratio(const PeerResult& result);
inline constexpr double kPeerFloor = 5;

// {"commit":..,"build":{..},"machine":{"cpu":..},"mesh":{..},"material":{..},..,
//  "runs":[{"name":..,"cpu_per_sim_s":..,"hold_force_n":..,..,"series":{"t":[..],..}}],
//  "floor":{"required":5,"ratio":..,"met":..}}
nlohmann::json to_json(const PeerResult& result, int series_every);
std::string format_peer(const PeerResult& result);

Subcommand add_peer_command(CLI::App& parent);

}  // namespace hvss::bench
