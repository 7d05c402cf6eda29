#include "bench/hvss_bench/scaling.h"

#include "bench/hvss_bench/parallel_runs.h"
#include "bench/hvss_bench/scene_run.h"
#include "common/mesh/mesh_loader.h"
#include "common/scene/method_names.h"
#include "common/scene/scene_loader.h"
#include "common/scene/scene_meshes.h"
#include "common/stats/percentile.h"
#include "server/loop/press_path.h"
#include "server/scene/tissue_scene.h"

#include <google/protobuf/text_format.h>
#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

namespace hvss::bench {
namespace {

constexpr double kForeignSize = 0.110;  // m: a foreign mesh is scaled to the kidney's length
constexpr double kBaseShare = 0.15;     // of its height held fixed
constexpr double kClearance = 0.005;    // m between the tool and the top at the start
constexpr double kEndOfStroke = 3.5;    // s on the press_tumour path

void set_vec(v1::Vec3* v, const Eigen::Vector3d& p) {
  v->set_x(p.x());
  v->set_y(p.y());
  v->set_z(p.z());
}

double median_of(const std::vector<double>& v) { return v.empty() ? 0 : stats::percentile(v, 0.5); }

}  // namespace

std::vector<ScalingCase> scaling_cases(const std::string& meshes_dir, const std::string& raptor,
                                       const std::vector<std::string>& kidney_sizes,
                                       const std::vector<std::string>& models) {
  std::vector<ScalingCase> out;
  for (const auto& m : models) {
    for (const auto& size : kidney_sizes) {
      const std::string name = size == "1x" ? "kidney" : "kidney_" + size;
      out.push_back({name, meshes_dir + "/" + name + ".msh", true, m});
    }
    if (!raptor.empty()) {
      if (std::filesystem::exists(raptor)) {
        out.push_back({"raptor", raptor, false, m});
      } else {
        spdlog::warn("scaling: {} not found: no raptor run (it is reference data in ../shared)",
                     raptor);
      }
    }
  }
  return out;
}

v1::Scene scaling_scene(const v1::Scene& base, const ScalingCase& c) {
  v1::Scene scene = base;
  // The kidney object alone (the first object of the kidney scene), with the case's mesh.
  v1::DeformableObject object = base.objects(0);
  scene.clear_objects();
  object.set_mesh(std::filesystem::absolute(c.mesh).string());
  object.set_model(scene::tissue_models().at(c.model));
  if (object.model() == v1::COROTATIONAL_FEM) {
    object.mutable_material()->clear_distance_scale();
    object.mutable_material()->clear_area_scale();
    object.mutable_material()->clear_volume_scale();
  }
  if (!c.kidney) {
    // A foreign shape: scaled to the kidney's size, held at its base.
    const auto loaded = mesh::load_mesh(c.mesh);
    Eigen::Vector3d lo = loaded.mesh.points.front(), hi = lo;
    for (const auto& p : loaded.mesh.points) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    const double scale = kForeignSize / (hi - lo).maxCoeff();
    object.set_name(c.name);
    object.set_mesh_scale(scale);
    object.clear_fixed_regions();
    auto* box = object.add_fixed_regions();
    const double pad = 1e-3 * kForeignSize;
    set_vec(box->mutable_min(), scale * lo - Eigen::Vector3d::Constant(pad));
    Eigen::Vector3d top = scale * hi + Eigen::Vector3d::Constant(pad);
    top.z() = scale * (lo.z() + kBaseShare * (hi.z() - lo.z()));
    set_vec(box->mutable_max(), top);
  }
  *scene.add_objects() = object;
  // The tool starts above the object's highest surface node (press_tumour aims at it).
  const auto meshes = scene::load_scene_meshes(scene);
  const auto& m = meshes.objects.front();
  Eigen::Vector3d highest = m.mesh.points[m.surface.triangles.front()[0]];
  for (const auto& t : m.surface.triangles) {
    for (auto v : t) {
      if (m.mesh.points[v].z() > highest.z()) highest = m.mesh.points[v];
    }
  }
  set_vec(scene.mutable_tool()->mutable_start(),
          highest + Eigen::Vector3d(0, 0, scene.tool().radius() + kClearance));
  std::string text;
  google::protobuf::TextFormat::PrintToString(scene, &text);
  return scene::parse_scene(text, "scaling scene (" + c.name + ")", "/");
}

ScalingRun run_scaling_case(const v1::Scene& base, const ScalingCase& c) {
  ScalingRun out;
  out.c = c;
  v1::Scene scene;
  scene::SceneMeshes meshes;
  try {
    scene = scaling_scene(base, c);
    meshes = scene::load_scene_meshes(scene);
  } catch (const std::exception& e) {
    out.error = e.what();
    spdlog::error("scaling: {} cannot run: {}", c.name, out.error);
    return out;
  }
  const auto& m = meshes.objects.front();
  out.nodes = static_cast<int>(m.mesh.points.size());
  out.tetrahedra = static_cast<int>(m.mesh.tets.size());
  out.surface_triangles = static_cast<int>(m.surface.triangles.size());
  auto tissue = scene::build_tissue_scene(scene, meshes);
  for (int i = 0; i < tissue.model.node_count(); ++i) out.fixed_nodes += tissue.model.is_fixed(i);
  const std::string object = scene.objects(0).name();
  const auto path =
      loop::press_tumour(tissue.tool.start, loop::top_of(tissue, object), tissue.tool.radius);
  loop::Simulation sim(scene, std::move(tissue));
  const TimedRun run = run_timed(sim, path, kEndOfStroke);
  std::vector<double> wall, cpu, collision, tissue_us, deformation, force, cg, per_iteration;
  for (std::size_t i = 0; i < run.steps.size(); ++i) {
    const auto& r = run.steps[i];
    out.peak_force_n = std::max(out.peak_force_n, r.force.norm());
    if (!r.contact) continue;
    wall.push_back(run.wall_us[i]);
    cpu.push_back(run.cpu_us[i]);
    collision.push_back(r.stage_us.collision_us);
    tissue_us.push_back(r.stage_us.tissue_us);
    deformation.push_back(r.stage_us.deformation_us);
    force.push_back(r.stage_us.force_us);
    cg.push_back(r.cg_iterations);
    if (r.cg_iterations > 0) per_iteration.push_back(r.stage_us.tissue_us / r.cg_iterations);
  }
  out.contact_steps = static_cast<long>(wall.size());
  out.step_us = median_of(wall);
  out.step_us_p99 = wall.empty() ? 0 : stats::percentile(wall, 0.99);
  out.cpu_us = median_of(cpu);
  out.collision_us = median_of(collision);
  out.tissue_us = median_of(tissue_us);
  out.deformation_us = median_of(deformation);
  out.force_us = median_of(force);
  out.cg_iterations = median_of(cg);
  out.tissue_us_per_cg_iteration = median_of(per_iteration);
  return out;
}

nlohmann::json to_json(const std::vector<ScalingRun>& runs) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& r : runs) {
    out.push_back({{"name", r.c.name},
                   {"mesh", std::filesystem::path(r.c.mesh).filename().string()},
                   {"model", r.c.model},
                   {"nodes", r.nodes},
                   {"tetrahedra", r.tetrahedra},
                   {"surface_triangles", r.surface_triangles},
                   {"fixed_nodes", r.fixed_nodes},
                   {"contact_steps", r.contact_steps},
                   {"step_us", r.step_us},
                   {"step_us_p99", r.step_us_p99},
                   {"cpu_us", r.cpu_us},
                   {"collision_us", r.collision_us},
                   {"tissue_us", r.tissue_us},
                   {"deformation_us", r.deformation_us},
                   {"force_us", r.force_us},
                   {"cg_iterations", r.cg_iterations},
                   {"tissue_us_per_cg_iteration", r.tissue_us_per_cg_iteration},
                   {"peak_force_n", r.peak_force_n},
                   {"error", r.error}});
  }
  return {{"runs", out}};
}

std::string format_scaling(const std::vector<ScalingRun>& runs) {
  std::ostringstream out;
  out << "mesh           model       nodes   tets  surf_tri  contact  step_us  tissue_us  "
         "collision_us  cg_it  us/cg_it\n";
  for (const auto& r : runs) {
    if (!r.error.empty()) {
      out << r.c.name << " " << r.c.model << ": not run: " << r.error << "\n";
      continue;
    }
    char line[240];
    std::snprintf(line, sizeof line,
                  "%-14s %-10s %6d %6d %9d %8ld %8.0f %10.0f %13.1f %6.1f %9.1f\n",
                  r.c.name.c_str(), r.c.model.c_str(), r.nodes, r.tetrahedra, r.surface_triangles,
                  r.contact_steps, r.step_us, r.tissue_us, r.collision_us, r.cg_iterations,
                  r.tissue_us_per_cg_iteration);
    out << line;
  }
  return out.str();
}

Subcommand add_scaling_command(CLI::App& parent) {
  struct Options {
    std::string scene = std::string(HVSS_SOURCE_DIR) + "/scenes/kidney_tumor.pbtxt";
    std::string meshes = std::string(HVSS_SOURCE_DIR) + "/scenes/meshes";
    std::string raptor =
        std::string(HVSS_SOURCE_DIR) + "/../shared/meshes/sofa/raptorTetra_19409.vtu";
    std::vector<std::string> sizes{"500", "0.25x", "0.5x", "1x", "2x", "4x", "50k"};
    std::vector<std::string> models{"mass_point", "fem"};
    int jobs = 1;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  auto* app = parent.add_subcommand(
      "scaling",
      "Step time against mesh size (kidney resamples ~500..~50 000 tetrahedra and SOFA's "
      "raptor), split into tissue and collision time (bench/hvss_bench/scaling.h)");
  app->add_option("--scene", o->scene, "Kidney scene (its first object, methods and rates)")
      ->capture_default_str();
  app->add_option("--sizes", o->sizes, "Kidney meshes kidney_<size>.msh (1x: kidney.msh)")
      ->check(CLI::IsMember({"500", "0.25x", "0.5x", "1x", "2x", "4x", "50k"}))
      ->capture_default_str();
  app->add_option("--raptor", o->raptor, "The foreign mesh (empty: none)")->capture_default_str();
  app->add_option("--models", o->models, "Tissue tiers")
      ->check(CLI::IsMember({"mass_point", "fem"}))
      ->capture_default_str();
  app->add_option("--jobs", o->jobs, "Runs in parallel (threads; they share the cores)")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  app->add_flag("--json", o->json, "Print one JSON object {\"runs\":[...]}");
  app->fallthrough();
  return {app, [o] {
            const auto scene = scene::load_scene(o->scene);
            const auto cases = scaling_cases(o->meshes, o->raptor, o->sizes, o->models);
            const auto runs =
                run_parallel<ScalingRun>(cases, o->jobs, [&](const ScalingCase& c, std::size_t i) {
                  auto r = run_scaling_case(scene, c);
                  if (!r.error.empty()) return r;
                  spdlog::info(
                      "scaling {}/{}: {} {} ({} tets): step {:.0f} us, tissue {:.0f} us, "
                      "collision {:.1f} us",
                      i + 1, cases.size(), c.name, c.model, r.tetrahedra, r.step_us, r.tissue_us,
                      r.collision_us);
                  return r;
                });
            std::cout << (o->json ? to_json(runs).dump() + "\n" : format_scaling(runs));
          }};
}

}  // namespace hvss::bench
