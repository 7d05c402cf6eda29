#pragma once
// What `hvss-bench peer` (peer.h) hands every solver it compares: one tetrahedral body as plain
// arrays (points, tetrahedra, outward boundary, fixed nodes, lumped masses, material), the press
// path, and the two measures read from every solver's node positions in the same way (the
// sphere's penetration into the surface, and which steps are in contact). No solver types here:
// hvss's tissue and Bullet's soft bodies are both built from these arrays.

#include "common/mesh/tet_mesh.h"
#include "common/scene/trajectory.h"
#include "common/stats/thread_cpu_time.h"

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <span>
#include <vector>

namespace hvss::bench {

struct PeerMaterial {
  double density = 0;         // kg/m^3
  double youngs_modulus = 0;  // E, Pa
  double poisson_ratio = 0;   // nu
  double damping_s = 0;       // stiffness-proportional (Rayleigh) damping D = damping_s K, s
};

struct PeerBody {
  std::vector<Eigen::Vector3d> points;  // m
  std::vector<mesh::Tet> tets;          // positive signed volume (the mesh loader's order)
  std::vector<mesh::Triangle> surface;  // the boundary, outward (right-handed normals)
  std::vector<bool> fixed;              // per point: held at its rest position
  PeerMaterial material;
};

// Lumped masses: density x 1/4 of the volume of each incident tetrahedron (the hvss tissue's
// lumping, tissue::MassPointModel::masses), per point; fixed points included.
std::vector<double> lumped_masses(const PeerBody& body);

// The tetrahedra's edges, each once, as (lower index, higher index) in first-seen order.
std::vector<std::array<int, 2>> unique_edges(std::span<const mesh::Tet> tets);

// Lamé's first parameter lambda and the shear modulus mu of (E, nu), 0 <= nu < 0.5.
struct Lame {
  double mu = 0, lambda = 0;
};
Lame lame(double youngs_modulus, double poisson_ratio);

// How deep a sphere (centre, radius) is in the closed surface `triangles` over `positions`:
// radius - the distance from the centre to the nearest triangle when the centre is outside,
// radius + that distance when it is inside (winding number > 1/2), 0 when they do not overlap.
// The same measure for every solver, and the one hvss's collision stage reports
// (collision::CollisionWorld::sphere_contacts).
double sphere_penetration(std::span<const Eigen::Vector3d> positions,
                          std::span<const mesh::Triangle> triangles, const Eigen::Vector3d& centre,
                          double radius);

// The press: from above `top` (the body's highest surface point) at `start`'s height down to touch
// at touch_s, `depth` into the surface by press_s, held until hold_s, back to `start` by release_s,
// at rest there until end_s. Minimum-jerk segments (scene::Trajectory).
struct PressTiming {
  double touch_s = 1.0;
  double press_s = 1.8;
  double hold_s = 2.8;
  double release_s = 3.6;
  double end_s = 4.0;
  // The hold's force and penetration are averaged over its last `settle_window_s`.
  double settle_window_s = 0.25;
};
scene::Trajectory press_path(const Eigen::Vector3d& start, const Eigen::Vector3d& top,
                             double radius, double depth, const PressTiming& timing);

// One step of a run as every solver's run records it; the tool is where the path is at `t`.
struct PeerStep {
  double t = 0;        // simulated time at the end of the step, s
  double tool_z = 0;   // tool centre height, m
  double force_z = 0;  // the solver's force on the tool along +z (out of the body), N
  // The support reaction along +z: minus the internal forces (elastic + damping) on the fixed
  // nodes, which at rest is what the tool pushes with (the body's internal forces sum to zero);
  // NaN where the solver has no internal forces to read (Bullet's position-based soft body).
  double reaction_z = 0;
  double penetration = 0;  // sphere_penetration after the step, m
  double cpu_s = 0;        // thread CPU time of the step (the solver's step only)
};

struct PeerRecord {
  std::vector<PeerStep> steps;
  double process_cpu_s = 0;  // the process's CPU time over the steps (a check: one thread)
  bool finite = true;        // every node position stayed finite
};

// Runs a solver along `path`, one step of `dt` at a time: step(i, centre) advances it by step i
// with the tool at `centre` (where the path is at the step's end), and only that is timed (the
// thread's and the process's CPU time); measure(record, centre) then fills the step's force,
// reaction and penetration from the solver's state and says whether that state is finite.
template <class Step, class Measure>
PeerRecord run_press(const scene::Trajectory& path, double dt, Step&& step, Measure&& measure) {
  PeerRecord out;
  const auto steps = static_cast<std::size_t>(std::ceil(path.duration() / dt - 1e-9));
  out.steps.reserve(steps);
  for (std::size_t i = 0; i < steps; ++i) {
    PeerStep s;
    s.t = static_cast<double>(i + 1) * dt;
    const Eigen::Vector3d centre = path.position(s.t);
    s.tool_z = centre.z();
    const double process0 = stats::process_cpu_seconds();
    const double cpu0 = stats::thread_cpu_seconds();
    step(i, centre);
    s.cpu_s = stats::thread_cpu_seconds() - cpu0;
    out.process_cpu_s += stats::process_cpu_seconds() - process0;
    out.finite = measure(s, centre) && out.finite;
    out.steps.push_back(s);
  }
  return out;
}

}  // namespace hvss::bench
