#include "bench/hvss_bench/peer.h"

#include "bench/hvss_bench/provenance.h"
#include "bench/hvss_bench/scaling.h"
#include "common/scene/press_path.h"
#include "common/scene/scene_loader.h"
#include "common/scene/scene_meshes.h"
#include "server/loop/simulation.h"
#include "server/scene/tissue_scene.h"

#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>

namespace hvss::bench {
namespace {

constexpr double kTouchTolerance = 1e-9;  // s: a step ending exactly at touch is not in contact

// The peer scene of one hvss tier: the foreign-mesh scene of hvss-bench scaling.
v1::Scene peer_scene(const v1::Scene& base, const std::string& mesh, const std::string& model) {
  return scaling_scene(base, {std::filesystem::path(mesh).stem().string(), mesh, false, model});
}

// The arrays of the scene's single object; its fixed nodes from the tissue hvss builds.
PeerBody body_of(const v1::Scene& scene, const scene::SceneMeshes& meshes,
                 const tissue::MassPointModel& model) {
  const auto& o = meshes.objects.front();
  PeerBody body;
  body.points = o.mesh.points;
  body.tets = o.mesh.tets;
  body.surface = o.surface.triangles;
  if (model.node_count() != static_cast<int>(body.points.size())) {
    throw std::runtime_error("peer: the tissue has " + std::to_string(model.node_count()) +
                             " nodes for the mesh's " + std::to_string(body.points.size()));
  }
  body.fixed.resize(body.points.size());
  const auto rest = model.rest_positions();
  for (std::size_t i = 0; i < body.points.size(); ++i) {
    if ((rest[i] - body.points[i]).norm() > 1e-12) {
      throw std::runtime_error("peer: tissue node " + std::to_string(i) +
                               " is not the mesh's point " + std::to_string(i));
    }
    body.fixed[i] = model.is_fixed(static_cast<int>(i));
  }
  const auto& m = scene.objects(0).material();
  body.material = {m.density_kg_m3(), m.youngs_modulus_pa(), m.poisson_ratio(), m.damping_s()};
  return body;
}

PeerRecord run_hvss(const v1::Scene& scene, const scene::Trajectory& path, const PeerBody& body) {
  const auto meshes = scene::load_scene_meshes(scene);
  auto tissue = scene::build_tissue_scene(scene, meshes);
  const double radius = tissue.tool.radius;
  loop::Simulation sim(scene, std::move(tissue));
  const auto& model = sim.tissue().model;
  std::vector<Eigen::Vector3d> internal(static_cast<std::size_t>(model.node_count()));
  loop::StepResult result;
  return run_press(
      path, sim.period(),
      [&](std::size_t, const Eigen::Vector3d& centre) { result = sim.step(centre); },
      [&](PeerStep& s, const Eigen::Vector3d& centre) {
        s.force_z = result.force.z();
        s.penetration = sphere_penetration(model.positions(), body.surface, centre, radius);
        model.internal_forces(internal);
        double reaction = 0;
        for (std::size_t k = 0; k < internal.size(); ++k) {
          if (body.fixed[k]) reaction -= internal[k].z();
        }
        s.reaction_z = reaction;
        return result.finite;
      });
}

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nullptr; }

void log_run(const PeerRun& r) {
  spdlog::info(
      "peer {}: {:.3f} CPU s per simulated s ({:.3f} in contact), hold force {:.4f} N, "
      "max penetration {:.3f} mm{}",
      r.name, r.cpu_per_sim_s, r.contact_cpu_per_sim_s, r.hold_force_n, 1e3 * r.penetration_max_m,
      r.record.finite ? "" : " (NOT finite)");
}

}  // namespace

void summarise(PeerRun& run, const PressTiming& timing, double dt) {
  const auto& steps = run.record.steps;
  run.simulated_s = static_cast<double>(steps.size()) * dt;
  double contact_cpu = 0, contact_s = 0, force = 0, reaction = 0, penetration = 0;
  int window = 0;
  run.cpu_s = 0;
  run.penetration_max_m = 0;
  for (const PeerStep& s : steps) {
    run.cpu_s += s.cpu_s;
    run.penetration_max_m = std::max(run.penetration_max_m, s.penetration);
    if (s.t > timing.touch_s + kTouchTolerance && s.t <= timing.release_s + kTouchTolerance) {
      contact_cpu += s.cpu_s;
      contact_s += dt;
    }
    if (s.t > timing.hold_s - timing.settle_window_s + kTouchTolerance &&
        s.t <= timing.hold_s + kTouchTolerance) {
      force += s.force_z;
      reaction += s.reaction_z;
      penetration += s.penetration;
      ++window;
    }
  }
  run.cpu_per_sim_s = run.simulated_s > 0 ? run.cpu_s / run.simulated_s : 0;
  run.contact_cpu_per_sim_s = contact_s > 0 ? contact_cpu / contact_s : 0;
  const double n = window > 0 ? window : std::nan("");
  run.hold_force_n = force / n;
  run.hold_reaction_n = reaction / n;  // NaN when the run has no reaction
  run.penetration_hold_m = penetration / n;
}

PeerResult run_peer(const v1::Scene& base, const PeerOptions& o) {
  const v1::Scene fem_scene = peer_scene(base, o.mesh, "fem");
  const auto meshes = scene::load_scene_meshes(fem_scene);
  const PeerBody body = [&] {
    const auto tissue = scene::build_tissue_scene(fem_scene, meshes);
    return body_of(fem_scene, meshes, tissue.model);
  }();
  PeerResult out;
  out.mesh = std::filesystem::path(o.mesh).filename().string();
  out.nodes = static_cast<int>(body.points.size());
  out.tetrahedra = static_cast<int>(body.tets.size());
  out.surface_triangles = static_cast<int>(body.surface.size());
  for (bool f : body.fixed) out.fixed_nodes += f;
  out.mesh_scale = fem_scene.objects(0).mesh_scale();
  out.material = body.material;
  out.tool_radius = fem_scene.tool().radius();
  out.depth = o.depth;
  out.dt = 1.0 / fem_scene.timing().server_rate_hz();
  out.timing = o.timing;
  out.cg_iterations = o.bullet.cg_iterations;
  if (std::abs(out.dt - o.bullet.dt) > 1e-12) {
    throw std::runtime_error("peer: the scene's server period is not Bullet's step");
  }
  const auto& s = fem_scene.tool().start();
  const auto path =
      press_path({s.x(), s.y(), s.z()}, scene::highest_point(body.points, body.surface),
                 out.tool_radius, o.depth, o.timing);

  // Every solver once per round, `repeats` rounds, so that a change in the machine's load
  // between rounds falls on all of them; each run's figures are its median-CPU repeat's.
  struct Spec {
    std::string name, solver, force;
    std::function<PeerRecord()> run;
  };
  std::vector<Spec> specs;
  const std::string reaction = "support reaction: -(elastic + damping forces on the fixed nodes)";
  const std::string hvss_force = "the force method (insert spring on the contact surface's hold)";
  specs.push_back({"bullet_deformable",
                   "Bullet btDeformableBodySolver, implicit, corotated linear FEM, " +
                       std::to_string(o.bullet.cg_iterations) + " CG iterations",
                   reaction,
                   [&] { return run_bullet_deformable(body, path, out.tool_radius, o.bullet); }});
  BulletPeerOptions converged = o.bullet;
  converged.cg_iterations = 0;
  if (o.converged) {
    specs.push_back(
        {"bullet_deformable_converged",
         "Bullet btDeformableBodySolver, its own cap (300 iterations) and tolerance", reaction,
         [&] { return run_bullet_deformable(body, path, out.tool_radius, converged); }});
  }
  specs.push_back({"bullet_classic",
                   "Bullet btSoftBody (position-based links, kLST 1), " +
                       std::to_string(o.bullet.classic_iterations) + " position iterations",
                   "contact impulses / dt on the sphere",
                   [&] { return run_bullet_classic(body, path, out.tool_radius, o.bullet); }});
  const v1::Scene mass_point_scene = peer_scene(base, o.mesh, "mass_point");
  specs.push_back({"hvss_mass_point",
                   "hvss mass points (Teschner), contact surface + insert spring", hvss_force,
                   [&] { return run_hvss(mass_point_scene, path, body); }});
  specs.push_back({"hvss_fem", "hvss corotational FEM, contact surface + insert spring", hvss_force,
                   [&] { return run_hvss(fem_scene, path, body); }});

  std::vector<std::vector<PeerRun>> tries(specs.size());
  for (int round = 0; round < o.repeats; ++round) {
    for (std::size_t k = 0; k < specs.size(); ++k) {
      PeerRun run;
      run.name = specs[k].name;
      run.solver = specs[k].solver;
      run.force_source = specs[k].force;
      run.record = specs[k].run();
      summarise(run, o.timing, out.dt);
      spdlog::debug("peer round {}: {} {:.3f} CPU s/s", round + 1, run.name, run.cpu_per_sim_s);
      tries[k].push_back(std::move(run));
    }
  }
  for (auto& t : tries) {
    std::vector<double> cpu;
    for (const auto& r : t) cpu.push_back(r.cpu_per_sim_s);
    std::sort(t.begin(), t.end(),
              [](const PeerRun& a, const PeerRun& b) { return a.cpu_per_sim_s < b.cpu_per_sim_s; });
    PeerRun run = std::move(t[t.size() / 2]);
    run.cpu_per_sim_s_repeats = std::move(cpu);
    log_run(run);
    out.runs.push_back(std::move(run));
  }
  return out;
}

double floor_ratio(const PeerResult& result) {
  double bullet = std::nan(""), fem = std::nan("");
  for (const auto& r : result.runs) {
    if (r.name == "bullet_deformable") bullet = r.cpu_per_sim_s;
    if (r.name == "hvss_fem") fem = r.cpu_per_sim_s;
  }
  return bullet / fem;
}

nlohmann::json to_json(const PeerResult& result, int series_every) {
  nlohmann::json runs = nlohmann::json::array();
  for (const auto& r : result.runs) {
    nlohmann::json t = nlohmann::json::array(), z = nlohmann::json::array(),
                   f = nlohmann::json::array(), reaction = nlohmann::json::array(),
                   pen = nlohmann::json::array();
    const auto& steps = r.record.steps;
    for (std::size_t i = 0; i < steps.size(); i += static_cast<std::size_t>(series_every)) {
      t.push_back(steps[i].t);
      z.push_back(steps[i].tool_z);
      f.push_back(steps[i].force_z);
      reaction.push_back(number_or_null(steps[i].reaction_z));
      pen.push_back(steps[i].penetration);
    }
    runs.push_back({{"name", r.name},
                    {"solver", r.solver},
                    {"force_source", r.force_source},
                    {"simulated_s", r.simulated_s},
                    {"cpu_s", r.cpu_s},
                    {"process_cpu_s", r.record.process_cpu_s},
                    {"cpu_per_sim_s", r.cpu_per_sim_s},
                    {"cpu_per_sim_s_repeats", r.cpu_per_sim_s_repeats},
                    {"contact_cpu_per_sim_s", r.contact_cpu_per_sim_s},
                    {"hold_force_n", number_or_null(r.hold_force_n)},
                    {"hold_reaction_n", number_or_null(r.hold_reaction_n)},
                    {"penetration_max_m", r.penetration_max_m},
                    {"penetration_hold_m", number_or_null(r.penetration_hold_m)},
                    {"finite", r.record.finite},
                    {"series",
                     {{"t", t},
                      {"tool_z", z},
                      {"force_z", f},
                      {"reaction_z", reaction},
                      {"penetration", pen}}}});
  }
  const double ratio = floor_ratio(result);
  const auto& tm = result.timing;
  return with_provenance({{"mesh",
                           {{"file", result.mesh},
                            {"nodes", result.nodes},
                            {"tetrahedra", result.tetrahedra},
                            {"surface_triangles", result.surface_triangles},
                            {"fixed_nodes", result.fixed_nodes},
                            {"scale", result.mesh_scale}}},
                          {"material",
                           {{"density_kg_m3", result.material.density},
                            {"youngs_modulus_pa", result.material.youngs_modulus},
                            {"poisson_ratio", result.material.poisson_ratio},
                            {"damping_s", result.material.damping_s}}},
                          {"tool_radius_m", result.tool_radius},
                          {"depth_m", result.depth},
                          {"dt_s", result.dt},
                          {"cg_iterations", result.cg_iterations},
                          {"path_s",
                           {{"touch", tm.touch_s},
                            {"pressed", tm.press_s},
                            {"hold_end", tm.hold_s},
                            {"released", tm.release_s},
                            {"end", tm.end_s},
                            {"settle_window", tm.settle_window_s}}},
                          {"runs", runs},
                          {"floor",
                           {{"required", kPeerFloor},
                            {"ratio", number_or_null(ratio)},
                            {"met", std::isfinite(ratio) && ratio >= kPeerFloor}}}});
}

std::string format_peer(const PeerResult& result) {
  std::ostringstream out;
  char line[320];
  std::snprintf(line, sizeof line,
                "peer: %s (%d nodes, %d tets, %d fixed), E = %.3g Pa, nu = %.2f, rho = %.0f "
                "kg/m^3, damping %.3g s; sphere r = %.1f mm pressed %.1f mm, dt = %.0f ms\n",
                result.mesh.c_str(), result.nodes, result.tetrahedra, result.fixed_nodes,
                result.material.youngs_modulus, result.material.poisson_ratio,
                result.material.density, result.material.damping_s, 1e3 * result.tool_radius,
                1e3 * result.depth, 1e3 * result.dt);
  out << line;
  out << "run                          CPU s/s  in contact  F hold (N)  reaction (N)  pen. max "
         "(mm)  pen. hold (mm)\n";
  for (const auto& r : result.runs) {
    std::snprintf(line, sizeof line, "%-28s %7.3f  %10.3f  %10.4f  %12.4f  %13.3f  %14.3f%s\n",
                  r.name.c_str(), r.cpu_per_sim_s, r.contact_cpu_per_sim_s, r.hold_force_n,
                  r.hold_reaction_n, 1e3 * r.penetration_max_m, 1e3 * r.penetration_hold_m,
                  r.record.finite ? "" : "  NOT finite");
    out << line;
  }
  for (const auto& r : result.runs) out << "  " << r.name << ": force = " << r.force_source << "\n";
  const double ratio = floor_ratio(result);
  std::snprintf(line, sizeof line,
                "floor: hvss_fem %.1fx cheaper per simulated second than bullet_deformable at %d "
                "iterations (required >= %.0fx): %s\n",
                ratio, result.cg_iterations, kPeerFloor,
                std::isfinite(ratio) && ratio >= kPeerFloor ? "met" : "NOT met");
  out << line;
  return out.str();
}

Subcommand add_peer_command(CLI::App& parent) {
  struct Options {
    std::string scene = std::string(HVSS_SOURCE_DIR) + "/scenes/kidney_tumor.pbtxt";
    PeerOptions peer;
    bool no_converged = false;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  o->peer.mesh = std::string(HVSS_SOURCE_DIR) + "/../shared/meshes/sofa/liver2.msh";
  auto* app = parent.add_subcommand(
      "peer",
      "The same press in Bullet's deformable FEM, Bullet's classic soft body and hvss's two "
      "tissue tiers, one after the other on one core (bench/hvss_bench/peer.h)");
  app->add_option("--scene", o->scene, "Kidney scene (its material, tool, methods and rates)")
      ->capture_default_str();
  app->add_option("--mesh", o->peer.mesh, "The body's mesh (z up; scaled to 110 mm)")
      ->check(CLI::ExistingFile)
      ->capture_default_str();
  app->add_option("--depth", o->peer.depth, "Press depth into the surface (m)")
      ->check(CLI::Range(1e-4, 0.02))
      ->capture_default_str();
  app->add_option("--iterations", o->peer.bullet.cg_iterations,
                  "CG iterations per step of Bullet's FEM")
      ->check(CLI::Range(1, 300))
      ->capture_default_str();
  app->add_option("--classic-iterations", o->peer.bullet.classic_iterations,
                  "Position iterations per step of Bullet's classic soft body")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  app->add_option("--repeats", o->peer.repeats,
                  "Runs of every solver, in rounds; CPU figures are the median run's")
      ->check(CLI::Range(1, 20))
      ->capture_default_str();
  app->add_flag("--no-converged", o->no_converged, "Skip the run of Bullet's FEM at its own cap");
  app->add_option("--series-every", o->peer.series_every, "Steps between two JSON series samples")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  app->add_flag("--json", o->json, "Print one JSON object instead of the table");
  app->fallthrough();
  return {app, [o] {
            o->peer.converged = !o->no_converged;
            const auto scene = scene::load_scene(o->scene);
            const auto result = run_peer(scene, o->peer);
            std::cout << (o->json ? to_json(result, o->peer.series_every).dump() + "\n"
                                  : format_peer(result));
          }};
}

}  // namespace hvss::bench
