#include "bench/hvss_bench/reference.h"

#include "bench/hvss_bench/parallel_runs.h"
#include "bench/hvss_bench/scene_run.h"
#include "bench/hvss_bench/scene_variant.h"
#include "common/scene/method_names.h"
#include "common/scene/scene_loader.h"

#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>

namespace hvss::bench {
namespace {

// Linear interpolation of the reference at t (clamped to its ends); `hint` walks forward.
SeriesSample at(std::span<const SeriesSample> ref, double t, std::size_t& hint) {
  while (hint + 1 < ref.size() && ref[hint + 1].time_s <= t) ++hint;
  if (t <= ref.front().time_s) return ref.front();
  if (hint + 1 >= ref.size()) return ref.back();
  const auto& a = ref[hint];
  const auto& b = ref[hint + 1];
  const double w = (t - a.time_s) / (b.time_s - a.time_s);
  return {t, (1 - w) * a.force + w * b.force, (1 - w) * a.penetration_m + w * b.penetration_m};
}

nlohmann::json to_json(const SeriesError& e) {
  return {{"force_rms_n", e.force_rms_n},
          {"force_relative", e.force_relative},
          {"force_max_n", e.force_max_n},
          {"penetration_max_m", e.penetration_max_m},
          {"penetration_rms_m", e.penetration_rms_m}};
}

nlohmann::json to_json(const LevelRun& r) {
  return {{"resolution", r.level.resolution}, {"dt_s", r.level.dt_s}, {"nodes", r.nodes},
          {"tetrahedra", r.tetrahedra},       {"cpu_s", r.cpu_s},     {"samples", r.series.size()}};
}

}  // namespace

SeriesError compare(std::span<const SeriesSample> run, std::span<const SeriesSample> ref) {
  if (ref.empty()) throw std::invalid_argument("compare: the reference has no samples");
  for (std::size_t i = 1; i < ref.size(); ++i) {
    if (!(ref[i].time_s > ref[i - 1].time_s)) {
      throw std::invalid_argument("compare: reference times must increase (sample " +
                                  std::to_string(i) + ")");
    }
  }
  SeriesError e;
  double sum_sq = 0, ref_sq = 0, pen_sq = 0;
  int pen_n = 0;
  std::size_t hint = 0;
  for (const auto& s : run) {
    const SeriesSample r = at(ref, s.time_s, hint);
    const double d = (s.force - r.force).norm();
    sum_sq += d * d;
    ref_sq += r.force.squaredNorm();
    e.force_max_n = std::max(e.force_max_n, d);
    e.penetration_max_m = std::max(e.penetration_max_m, s.penetration_m);
    if (s.penetration_m > 0) {
      pen_sq += s.penetration_m * s.penetration_m;
      ++pen_n;
    }
  }
  const double n = std::max<double>(1, static_cast<double>(run.size()));
  e.force_rms_n = std::sqrt(sum_sq / n);
  e.force_relative = ref_sq > 0 ? std::sqrt(sum_sq / ref_sq) : NAN;
  e.penetration_rms_m = pen_n > 0 ? std::sqrt(pen_sq / pen_n) : 0.0;
  return e;
}

std::vector<ReferenceLevel> convergence_levels(const ReferenceSpec& spec) {
  if (spec.resolutions.empty() || spec.dts.empty()) {
    throw std::invalid_argument("reference: needs at least one resolution and one dt");
  }
  std::vector<ReferenceLevel> out;
  for (const auto& r : spec.resolutions) out.push_back({r, spec.dts.back()});
  for (std::size_t i = 0; i + 1 < spec.dts.size(); ++i) {
    out.push_back({spec.resolutions.back(), spec.dts[i]});
  }
  // The reference (finest, smallest) last.
  std::rotate(out.begin() + static_cast<long>(spec.resolutions.size()) - 1,
              out.begin() + static_cast<long>(spec.resolutions.size()), out.end());
  return out;
}

LevelRun run_level(const v1::Scene& base, const ReferenceSpec& spec, const ReferenceLevel& level) {
  SceneVariant v;
  v.resolution = level.resolution;
  v.model = spec.model;
  v.deformation = spec.deformation;
  v.force = spec.force;
  v.server_rate_hz = 1.0 / level.dt_s;
  v.tissue_dt_s = level.dt_s;
  v.penalty_stiffness_scale = spec.penalty_stiffness_scale;
  const TimedRun run = run_press_tumour_timed(apply_variant(base, v));
  LevelRun out;
  out.level = level;
  out.nodes = run.nodes;
  out.tetrahedra = run.tetrahedra;
  out.cpu_s = run.cpu_s;
  out.series.reserve(run.steps.size());
  for (const auto& r : run.steps) out.series.push_back({r.time, r.force, r.penetration});
  return out;
}

std::vector<LevelRun> run_convergence(const v1::Scene& scene, const ReferenceSpec& spec, int jobs) {
  const auto levels = convergence_levels(spec);
  // The dearest levels first, so the threads finish together.
  std::vector<std::size_t> order(levels.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = order.size() - 1 - i;
  auto runs = run_parallel<LevelRun>(order, jobs, [&](std::size_t i, std::size_t) {
    auto r = run_level(scene, spec, levels[i]);
    spdlog::info("reference: level {} dt {:g} ms ({} nodes, {} tets): {:.1f} s cpu",
                 r.level.resolution, r.level.dt_s * 1e3, r.nodes, r.tetrahedra, r.cpu_s);
    return r;
  });
  std::reverse(runs.begin(), runs.end());
  return runs;
}

nlohmann::json convergence_json(const std::vector<LevelRun>& levels) {
  if (levels.empty()) throw std::invalid_argument("reference: no levels");
  const LevelRun& ref = levels.back();
  auto finer = [&](std::size_t i) -> const LevelRun* {
    // Same axis: same dt (the resolution axis) or same resolution (the dt axis), next finer.
    const auto& l = levels[i].level;
    for (std::size_t j = i + 1; j < levels.size(); ++j) {
      const auto& m = levels[j].level;
      if (m.dt_s == l.dt_s || m.resolution == l.resolution) return &levels[j];
    }
    return nullptr;
  };
  nlohmann::json out{{"reference", to_json(ref)}, {"levels", nlohmann::json::array()}};
  for (std::size_t i = 0; i < levels.size(); ++i) {
    auto j = to_json(levels[i]);
    j["axis"] = levels[i].level.dt_s == ref.level.dt_s ? "resolution" : "dt";
    j["vs_reference"] = to_json(compare(levels[i].series, ref.series));
    const LevelRun* f = finer(i);
    j["vs_next_finer"] = f ? to_json(compare(levels[i].series, f->series)) : nlohmann::json();
    if (f) j["next_finer"] = {{"resolution", f->level.resolution}, {"dt_s", f->level.dt_s}};
    double peak = 0;
    for (const auto& s : levels[i].series) peak = std::max(peak, s.force.norm());
    j["peak_force_n"] = peak;
    out["levels"].push_back(j);
  }
  return out;
}

std::string format_convergence(const nlohmann::json& study) {
  std::ostringstream out;
  out << "axis        resolution  dt_ms   nodes   tets   cpu_s  peak_N   err_vs_ref(rel)  "
         "err_vs_next_finer(rel)\n";
  for (const auto& l : study["levels"]) {
    char line[240];
    const auto& f = l["vs_next_finer"];
    std::snprintf(line, sizeof line, "%-11s %-10s %6.2f %7d %6d %7.1f %7.4f  %15.4g  %15s\n",
                  l["axis"].get<std::string>().c_str(), l["resolution"].get<std::string>().c_str(),
                  1e3 * l["dt_s"].get<double>(), l["nodes"].get<int>(), l["tetrahedra"].get<int>(),
                  l["cpu_s"].get<double>(), l["peak_force_n"].get<double>(),
                  l["vs_reference"]["force_relative"].get<double>(),
                  f.is_null() ? "-" : std::to_string(f["force_relative"].get<double>()).c_str());
    out << line;
  }
  return out.str();
}

void write_series_csv(const std::filesystem::path& file, std::span<const SeriesSample> series,
                      const std::string& comment, int every) {
  std::ofstream out(file);
  if (!out) throw std::runtime_error(file.string() + ": cannot write");
  std::istringstream lines(comment);
  for (std::string l; std::getline(lines, l);) out << "# " << l << '\n';
  out << "time_s,force_x_n,force_y_n,force_z_n,penetration_m\n";
  out.precision(9);
  for (std::size_t i = 0; i < series.size(); ++i) {
    if (every > 1 && (i + 1) % static_cast<std::size_t>(every) != 0) continue;
    const auto& s = series[i];
    out << s.time_s << ',' << s.force.x() << ',' << s.force.y() << ',' << s.force.z() << ','
        << s.penetration_m << '\n';
  }
  if (!out) throw std::runtime_error(file.string() + ": write failed");
}

Series read_series_csv(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ": cannot read the reference series");
  static constexpr const char* kFields[] = {"time_s", "force_x_n", "force_y_n", "force_z_n",
                                            "penetration_m"};
  Series out;
  bool header = false;
  int line_no = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    const std::string where = file.string() + ":" + std::to_string(line_no) + ": ";
    if (!header) {
      if (line != "time_s,force_x_n,force_y_n,force_z_n,penetration_m") {
        throw std::runtime_error(where +
                                 "expected the header "
                                 "'time_s,force_x_n,force_y_n,force_z_n,penetration_m'");
      }
      header = true;
      continue;
    }
    double v[5];
    std::istringstream cells(line);
    std::string cell;
    for (int k = 0; k < 5; ++k) {
      if (!std::getline(cells, cell, ',')) {
        throw std::runtime_error(where + "missing field " + kFields[k]);
      }
      std::size_t used = 0;
      try {
        v[k] = std::stod(cell, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != cell.size() || !std::isfinite(v[k])) {
        throw std::runtime_error(where + kFields[k] + ": not a finite number ('" + cell + "')");
      }
    }
    if (std::getline(cells, cell, ',')) {
      throw std::runtime_error(where + "more than 5 fields");
    }
    if (!out.empty() && !(v[0] > out.back().time_s)) {
      throw std::runtime_error(where + "time_s must increase");
    }
    out.push_back({v[0], Eigen::Vector3d(v[1], v[2], v[3]), v[4]});
  }
  if (out.empty()) throw std::runtime_error(file.string() + ": no samples");
  return out;
}

Subcommand add_reference_command(CLI::App& parent) {
  struct Options {
    std::string scene = std::string(HVSS_SOURCE_DIR) + "/scenes/kidney_tumor.pbtxt";
    ReferenceSpec spec;
    std::string model = "fem";
    std::string deformation = "penalty";
    std::string force = "penalty";
    int jobs = 1;
    bool json = false;
    std::string csv;
    double csv_rate_hz = 1000;
  };
  auto o = std::make_shared<Options>();
  auto* app = parent.add_subcommand(
      "reference",
      "Converged reference of the kidney scene on press_tumour (finest mesh, smallest dt) and "
      "the convergence study that shows it (bench/hvss_bench/reference.h)");
  app->add_option("--scene", o->scene, "Scene file")->capture_default_str();
  app->add_option("--resolutions", o->spec.resolutions, "Mesh resolutions, coarse to fine")
      ->capture_default_str();
  app->add_option("--dts", o->spec.dts, "Tissue steps = server periods (s), coarse to fine")
      ->check(CLI::Range(1e-5, 0.004))
      ->capture_default_str();
  app->add_option("--model", o->model, "Tissue tier of the reference")
      ->check(CLI::IsMember({"fem", "mass_point"}))
      ->capture_default_str();
  app->add_option("--deformation", o->deformation, "Deformation method of the reference")
      ->check(CLI::IsMember(scene::deformation_methods()))
      ->capture_default_str();
  app->add_option("--force", o->force, "Force method of the reference")
      ->check(CLI::IsMember(scene::force_methods()))
      ->capture_default_str();
  app->add_option("--penalty-scale", o->spec.penalty_stiffness_scale,
                  "Multiplies the scene's penalty stiffness")
      ->check(CLI::Range(0.01, 100.0))
      ->capture_default_str();
  app->add_option("--jobs", o->jobs, "Levels in parallel (threads)")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  app->add_flag("--json", o->json, "Print the study as one JSON object");
  app->add_option("--csv", o->csv, "Write the reference's force and penetration series here");
  app->add_option("--csv-rate", o->csv_rate_hz, "Sample rate of that CSV (Hz; decimated)")
      ->check(CLI::Range(1.0, 1e6))
      ->capture_default_str();
  app->fallthrough();
  return {app, [o] {
            o->spec.model = scene::tissue_models().at(o->model);
            o->spec.deformation = scene::deformation_methods().at(o->deformation);
            o->spec.force = scene::force_methods().at(o->force);
            const auto scene = scene::load_scene(o->scene);
            const auto levels = run_convergence(scene, o->spec, o->jobs);
            const auto study = convergence_json(levels);
            if (!o->csv.empty()) {
              const auto& ref = levels.back();
              const int every = std::max(
                  1, static_cast<int>(std::lround(1.0 / (o->csv_rate_hz * ref.level.dt_s))));
              std::ostringstream comment;
              comment << "Converged reference of " << o->scene.substr(o->scene.rfind('/') + 1)
                      << " on press_tumour (hvss-bench reference, bench/hvss_bench/reference.h):\n"
                      << o->model << " tier, " << o->deformation << " + " << o->force
                      << " (penalty stiffness x" << o->spec.penalty_stiffness_scale
                      << "), resolution " << ref.level.resolution << " (" << ref.nodes << " nodes, "
                      << ref.tetrahedra << " tetrahedra), dt = server period = " << ref.level.dt_s
                      << " s; one sample in " << every << ".";
              write_series_csv(o->csv, ref.series, comment.str(), every);
            }
            std::cout << (o->json ? study.dump() + "\n" : format_convergence(study));
          }};
}

}  // namespace hvss::bench
