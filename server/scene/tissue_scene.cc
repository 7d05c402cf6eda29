#include "server/scene/tissue_scene.h"

#include <algorithm>

#include "common/scene/scene_error.h"
#include "server/scene/binding_finder.h"
#include "server/scene/scene_loader.h"

#include <spdlog/spdlog.h>

namespace hvss::scene {
namespace {

tissue::Material material(const v1::MassPointMaterial& m) {
  tissue::Material out;
  out.density = m.density_kg_m3();
  out.youngs_modulus = m.youngs_modulus_pa();
  out.poisson_ratio = m.poisson_ratio();
  out.damping_s = m.damping_s();
  out.distance_scale = m.distance_scale();
  out.area_scale = m.area_scale();
  out.volume_scale = m.volume_scale();
  return out;
}

bool inside(const v1::Box& box, const Eigen::Vector3d& p) {
  return p.x() >= box.min().x() && p.x() <= box.max().x() && p.y() >= box.min().y() &&
         p.y() <= box.max().y() && p.z() >= box.min().z() && p.z() <= box.max().z();
}

std::vector<mesh::Index> fixed_nodes(const v1::DeformableObject& object, const mesh::TetMesh& m) {
  std::vector<mesh::Index> out;
  for (mesh::Index i = 0; i < static_cast<mesh::Index>(m.points.size()); ++i) {
    for (const auto& box : object.fixed_regions()) {
      if (inside(box, m.points[i])) {
        out.push_back(i);
        break;
      }
    }
  }
  return out;
}

int index_of(const v1::Scene& scene, const std::string& name) {
  for (int i = 0; i < scene.objects_size(); ++i) {
    if (scene.objects(i).name() == name) return i;
  }
  return -1;
}

}  // namespace

TissueScene build_tissue_scene(const v1::Scene& scene, const SceneMeshes& meshes) {
  std::vector<tissue::BodySpec> bodies;
  std::vector<tissue::Binding> bindings;
  for (int i = 0; i < scene.objects_size(); ++i) {
    const auto& object = scene.objects(i);
    const auto& meshed = meshes.objects[i];
    tissue::BodySpec body;
    body.name = object.name();
    body.mesh = meshed.mesh;
    body.surface = meshed.surface.triangles;
    body.material = material(object.material());
    body.model = object.model() == v1::COROTATIONAL_FEM ? tissue::TissueModelKind::corotational_fem
                                                        : tissue::TissueModelKind::mass_point;
    body.fixed_nodes = fixed_nodes(object, meshed.mesh);
    if (!object.fixed_regions().empty() && body.fixed_nodes.empty()) {
      throw SceneError("objects[" + std::to_string(i) + "].fixed_regions: no node of '" +
                       object.name() + "' lies inside the fixed regions");
    }
    spdlog::info("{}: {} points, {} tetrahedra, {} surface triangles, {} fixed nodes, {}",
                 body.name, body.mesh.points.size(), body.mesh.tets.size(), body.surface.size(),
                 body.fixed_nodes.size(), v1::TissueModel_Name(object.model()));
    if (!object.bound_to().empty()) {
      const int target = index_of(scene, object.bound_to());
      auto found =
          find_bindings(meshed.mesh, meshes.objects[target].mesh,
                        {i, target, object.bind_distance(), object.bind_stiffness_n_per_m()});
      if (found.empty()) {
        throw SceneError("objects[" + std::to_string(i) + "].bound_to: no node of '" +
                         object.name() + "' lies within bind_distance of '" + object.bound_to() +
                         "'");
      }
      spdlog::info("{}: {} nodes bound to {}", object.name(), found.size(), object.bound_to());
      bindings.insert(bindings.end(), found.begin(), found.end());
    }
    bodies.push_back(std::move(body));
  }

  const auto integrator = scene.integrator() == v1::VERLET ? tissue::IntegratorKind::verlet
                                                           : tissue::IntegratorKind::implicit_euler;
  TissueScene out{tissue::MassPointModel(std::move(bodies), std::move(bindings), integrator),
                  collision::CollisionWorld(),
                  {},
                  {}};
  const auto& g = scene.gravity();
  out.model.set_gravity({g.x(), g.y(), g.z()});
  tissue::ImplicitSolverOptions solver = out.model.solver_options();
  solver.preconditioner = scene.solver().preconditioner() == v1::BLOCK_JACOBI
                              ? tissue::ImplicitSolverOptions::Preconditioner::block_jacobi
                              : tissue::ImplicitSolverOptions::Preconditioner::two_level;
  const v1::Solver& given = scene.solver();
  if (given.has_cg_tolerance()) solver.cg_tolerance = given.cg_tolerance();
  if (given.has_coarse_nodes_per_aggregate()) {
    solver.coarse_nodes_per_aggregate = given.coarse_nodes_per_aggregate();
  }
  if (given.has_coarse_rotations()) solver.coarse_rotations = given.coarse_rotations();
  if (given.has_coarse_refresh_steps()) solver.coarse_refresh_steps = given.coarse_refresh_steps();
  if (given.has_sleeping()) solver.sleeping = given.sleeping();
  if (given.has_sleep_velocity_m_s()) solver.sleep_velocity = given.sleep_velocity_m_s();
  if (given.has_sleep_force_n()) solver.sleep_force = given.sleep_force_n();
  if (given.has_sleep_steps()) solver.sleep_steps = given.sleep_steps();
  solver.step_budget = step_budget_s(scene, false);
  out.model.set_solver_options(solver);

  const auto& touches = scene.tool().touches();
  std::vector<int> tool_pairs;
  for (int i = 0; i < scene.objects_size(); ++i) {
    const bool touchable = touches.empty() || std::find(touches.begin(), touches.end(),
                                                        scene.objects(i).name()) != touches.end();
    TissueSurface surface{scene.objects(i).name(), i, meshes.objects[i].surface.triangles,
                          touchable};
    const auto offset = static_cast<mesh::Index>(out.model.node_offset(i));
    for (auto& t : surface.triangles) {
      for (auto& v : t) v += offset;
    }
    const int id = out.world.add_surface(surface.object, out.model.positions(), surface.triangles);
    if (id != static_cast<int>(out.surfaces.size())) {
      throw std::logic_error("collision surface ids must be dense and in order");
    }
    if (touchable) tool_pairs.push_back(id);
    out.surfaces.push_back(std::move(surface));
  }
  // The pairs the scene says matter: the others are never tested (collision_world.h).
  if (!touches.empty()) out.world.set_tool_pairs(tool_pairs);

  out.tool.radius = scene.tool().radius();
  out.tool.start = {scene.tool().start().x(), scene.tool().start().y(), scene.tool().start().z()};
  out.tool.mesh = meshes.tool.mesh;
  return out;
}

void apply_step_budget(TissueScene& tissue, const v1::Scene& scene, bool real_time) {
  tissue::ImplicitSolverOptions o = tissue.model.solver_options();
  o.step_budget = step_budget_s(scene, real_time);
  tissue.model.set_solver_options(o);
}

}  // namespace hvss::scene
