#pragma once
// `hvss-bench peer`: hvss's tissue beside a peer, Bullet's soft bodies, on one press in one
// process, each run after the other on the calling thread (its CPU time per step measured alone).
//
// The body: one SOFA mesh (default SOFA's liver, ../shared/meshes/sofa/liver2.msh: 507 nodes /
// 1493 tetrahedra; an organ like the kidney scene's, with a broad top to press, and surface edges
// of ~7 mm, where liver.msh's 15 mm let the 5 mm sphere fall between the nodes of Bullet's
// node-based contacts and the armadillo's highest point is its tail tip, which bends away), built
// as hvss-bench scaling builds a foreign mesh (scaling.h): scaled to the kidney's 110 mm, its
// lowest 15 % along z held fixed, the kidney's material (E 10 kPa, nu 0.45, 1050 kg/m^3,
// damping_s 0.01 s) and tool (sphere r = 5 mm). The press (peer_body.h): from 5 mm above the
// highest surface node down, `depth` in, held 1 s, released, one step per 4 ms (the
// kidney scene's server period) for 4 s.
//
// The runs, each from the same arrays (PeerBody):
//   bullet_deformable            Bullet's FEM (bullet_peer.h) at `cg_iterations` CG
//                                iterations per step;
//   bullet_deformable_converged  the same at Bullet's own cap and tolerance (optional);
//   bullet_classic               Bullet's position-based soft body;
//   hvss_mass_point, hvss_fem    hvss's two tiers through loop::Simulation as the server runs
//                                them (the kidney scene's methods: contact surface + insert
//                                spring, its solver settings, region sleeping).
// Reported per run: thread CPU seconds per simulated second (over the whole press and over the
// steps in contact), the force on the tool at the hold (the mean of its +z component over the
// hold's last settle_window_s: hvss, its force method; Bullet's FEM, the support reaction;
// Bullet's classic body, the contact impulses / dt; see bullet_peer.h), the support reaction
// where there is one, and the penetration of the sphere into the surface (max over the run, mean
// over the hold window), measured the same way on every solver's node positions.
// The floor: hvss's FEM tier at least 5x cheaper per simulated second than Bullet's deformable
// solver at 10 iterations and the same step.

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
