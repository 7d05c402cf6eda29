#pragma once
// `hvss-bench scaling`: server step time against mesh size, split into the tissue's
// time and the collision's, from ~500 to ~50 000 tetrahedra: the kidney resampled
// (scenes/meshes/kidney_<size>.msh) and a shape no one here made (SOFA's raptor,
// ../shared/meshes/sofa/raptorTetra_19409.vtu).
//
// One run per (mesh, tissue tier): the mesh as the scene's only deformable object (the kidney's
// material, the scene's methods and rates), held fixed at its support (the kidney: the scene's
// hilum box; the raptor: its lowest 15 % along z, like an object resting on a table); the
// press_tumour motion aimed at the object's highest surface node (approach, press 5 mm, stroke
// 6 mm), stopped at the end of the stroke. Times are medians over the steps in contact
// (StageTimes of loop::Simulation): what the scaling is about is the contact, since a body at
// rest sleeps. Expectation: the tissue's time near-linear in points (one CG
// iteration is linear; the iteration count grows slowly with the two-level preconditioner),
// the collision's sub-linear (the BVH refit is linear in *surface* triangles, ~N^(2/3), the
// sphere queries logarithmic).

#include "bench/hvss_bench/subcommand.h"
#include "hvss/v1/scene.pb.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace hvss::bench {

struct ScalingCase {
  std::string name;    // "kidney_500", ..., "raptor"
  std::string mesh;    // file
  bool kidney = true;  // false: a foreign mesh, scaled to the kidney's 110 mm and held at its base
  std::string model = "mass_point";
};

struct ScalingRun {
  ScalingCase c;
  int nodes = 0, tetrahedra = 0, surface_triangles = 0, fixed_nodes = 0;
  long contact_steps = 0;
  // Medians over the contact steps, µs (wall) and CG iterations per step.
  double step_us = 0, step_us_p99 = 0, cpu_us = 0;
  double collision_us = 0, tissue_us = 0, deformation_us = 0, force_us = 0;
  double cg_iterations = 0;
  double tissue_us_per_cg_iteration = 0;
  double peak_force_n = 0;
  // Why the case could not run (e.g. a foreign mesh whose surface is not closed and oriented,
  // which the scene refuses: collision's inside test needs one); empty when it ran.
  std::string error;
};

// `meshes_dir`: scenes/meshes; `raptor`: the SOFA file (empty or missing: no raptor case).
std::vector<ScalingCase> scaling_cases(const std::string& meshes_dir, const std::string& raptor,
                                       const std::vector<std::string>& kidney_sizes,
                                       const std::vector<std::string>& models);

// The single-object scene of a case, built from the kidney scene `base` (a foreign mesh's object is
// named after the case; hvss-bench peer builds its body the same way). Throws SceneError or
// mesh::MeshError naming the mesh when it cannot be used (e.g. its surface is not closed).
v1::Scene scaling_scene(const v1::Scene& base, const ScalingCase& c);
// A case that cannot be built comes back with `error` set (logged), not as an exception: one bad
// foreign mesh does not cost the other runs.
ScalingRun run_scaling_case(const v1::Scene& base, const ScalingCase& c);

nlohmann::json to_json(const std::vector<ScalingRun>& runs);
std::string format_scaling(const std::vector<ScalingRun>& runs);

Subcommand add_scaling_command(CLI::App& parent);

}  // namespace hvss::bench
