// hvss-server: loads a scene and runs the hybrid collision response on it.
//   --describe            print the scene's objects as JSON and exit
//   --offline             run against a scripted tool path with no network
// The networked server (DDS) arrives with issue #4.

#include "common/cli/command_line.h"
#include "server/deformation/make_deformation.h"
#include "server/loop/offline_run.h"
#include "server/loop/simulation.h"
#include "server/loop/trajectory.h"
#include "server/scene/scene_loader.h"
#include "server/scene/scene_meshes.h"
#include "server/scene/tissue_scene.h"

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <iostream>
#include <map>

namespace {

using hvss::v1::DeformationMethod;
using hvss::v1::ForceMethod;

const std::map<std::string, DeformationMethod> kDeformations{
    {"penalty", hvss::v1::DEFORMATION_PENALTY},
    {"contact_surface", hvss::v1::DEFORMATION_CONTACT_SURFACE},
    {"insert_spring", hvss::v1::DEFORMATION_INSERT_SPRING}};
const std::map<std::string, ForceMethod> kForces{
    {"penalty", hvss::v1::FORCE_PENALTY},
    {"deformable_model", hvss::v1::FORCE_DEFORMABLE_MODEL},
    {"insert_spring", hvss::v1::FORCE_INSERT_SPRING}};

nlohmann::json describe(const hvss::scene::SceneMeshes& meshes) {
  nlohmann::json objects = nlohmann::json::array();
  auto add = [&](const hvss::scene::MeshedObject& o) {
    objects.push_back({{"name", o.name},
                       {"points", o.mesh.points.size()},
                       {"tetrahedra", o.mesh.tets.size()},
                       {"surface_triangles", o.surface.triangles.size()}});
  };
  for (const auto& o : meshes.objects) add(o);
  add(meshes.tool);
  return {{"objects", objects}};
}

// The highest surface point of `object` (the top of the tumour for press_tumour).
Eigen::Vector3d top_of(const hvss::scene::TissueScene& tissue, const std::string& object) {
  for (const auto& s : tissue.surfaces) {
    if (s.object != object) continue;
    Eigen::Vector3d top = tissue.model.positions()[s.triangles.front()[0]];
    for (const auto& t : s.triangles) {
      for (auto v : t) {
        if (tissue.model.positions()[v].z() > top.z()) top = tissue.model.positions()[v];
      }
    }
    return top;
  }
  throw std::runtime_error("the built-in press_tumour path needs an object named '" + object + "'");
}

void write_json(const std::string& file, const nlohmann::json& j) {
  std::ofstream out(file);
  if (!out) throw std::runtime_error(file + ": cannot write");
  out << j.dump(2) << '\n';
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hvss-server: the hybrid collision response on a scene (Li, Gu, Zhang et al.)",
               "hvss-server"};
  std::string scene_file, trajectory = "press_tumour", trace_file, summary_file, log_level = "info";
  std::string deformation, force;
  bool describe_only = false, offline = false;
  app.add_option("--scene", scene_file, "Scene file (protobuf text format)")->required();
  app.add_flag("--describe", describe_only, "Print the scene's objects as JSON on stdout and exit");
  app.add_flag("--offline", offline, "Run against a scripted tool path, no network");
  app.add_option("--trajectory", trajectory,
                 "Built-in path name (press_tumour) or a CSV file t,x,y,z (s, m)")
      ->capture_default_str();
  app.add_option("--trace", trace_file, "Write one CSV row per server step");
  app.add_option("--summary-json", summary_file, "Write a JSON summary of the run");
  app.add_option("--deformation", deformation, "Override the scene's deformation method")
      ->check(CLI::IsMember(kDeformations));
  app.add_option("--force", force, "Override the scene's force-feedback method")
      ->check(CLI::IsMember(kForces));
  hvss::cli::add_log_level(app, log_level);
  if (auto code = hvss::cli::parse(app, argc, argv, log_level)) return *code;

  try {
    auto scene = hvss::scene::load_scene(scene_file);
    if (!deformation.empty())
      scene.mutable_methods()->set_deformation(kDeformations.at(deformation));
    if (!force.empty()) scene.mutable_methods()->set_force(kForces.at(force));
    const auto meshes = hvss::scene::load_scene_meshes(scene);
    if (describe_only) {
      std::cout << describe(meshes).dump() << '\n';
      return 0;
    }
    if (!offline) {
      spdlog::error("the networked server (DDS) is not implemented yet (issue #4); use --offline");
      return 1;
    }
    auto tissue = hvss::scene::build_tissue_scene(scene, meshes);
    const auto path = trajectory == "press_tumour"
                          ? hvss::loop::press_tumour(tissue.tool.start, top_of(tissue, "tumour"),
                                                     tissue.tool.radius)
                          : hvss::loop::load_trajectory(trajectory);
    hvss::loop::Simulation sim(scene, std::move(tissue));
    spdlog::info("offline run: {} s at {} Hz, deformation {}, force {}", path.duration(),
                 scene.timing().server_rate_hz(), sim.deformation_name(), sim.force_name());
    std::ofstream trace;
    if (!trace_file.empty()) {
      trace.open(trace_file);
      if (!trace) throw std::runtime_error(trace_file + ": cannot write trace");
    }
    const auto s = hvss::loop::run_offline(
        sim, path, trace_file.empty() ? hvss::loop::StepObserver{} : hvss::loop::csv_trace(trace));
    spdlog::info(
        "{} steps, {:.0f} sim ms in {:.0f} CPU ms (x{:.2f} real time), step median {:.0f} us "
        "p99 {:.0f} us, peak force {:.3f} N, max penetration {:.2f} mm",
        s.steps, s.sim_ms, s.cpu_ms, s.realtime_factor, s.step_us_median, s.step_us_p99,
        s.peak_force_n, 1e3 * s.max_penetration_m);
    if (!summary_file.empty()) {
      write_json(summary_file, {{"sim_ms", s.sim_ms},
                                {"cpu_ms", s.cpu_ms},
                                {"realtime_factor", s.realtime_factor},
                                {"step_us", {{"median", s.step_us_median}, {"p99", s.step_us_p99}}},
                                {"steps", s.steps},
                                {"deformation", sim.deformation_name()},
                                {"force", sim.force_name()},
                                {"peak_force_n", s.peak_force_n},
                                {"max_penetration_m", s.max_penetration_m},
                                {"non_finite_steps", s.non_finite_steps}});
    }
    return s.non_finite_steps == 0 ? 0 : 3;
  } catch (const hvss::deformation::NotImplemented& e) {
    spdlog::error("{}", e.what());
    return 1;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}
