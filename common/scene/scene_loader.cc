#include "common/scene/scene_loader.h"

#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

namespace hvss::scene {
namespace {

// Collects the first syntax error with its position (protobuf reports 0-based line/column).
class FirstError : public google::protobuf::io::ErrorCollector {
 public:
  void AddError(int line, int column, const std::string& message) override {
    if (message_.empty()) {
      line_ = line;
      message_ = std::to_string(line + 1) + ":" + std::to_string(column + 1) + ": " + message;
    }
  }
  void AddWarning(int, int, const std::string&) override {}
  const std::string& message() const { return message_; }
  int line() const { return line_; }

 private:
  std::string message_;
  int line_ = -1;
};

// The 0-based line `n` of `text`, trimmed, for quoting in an error.
std::string line_of(std::string_view text, int n) {
  std::size_t start = 0;
  for (int i = 0; i < n && start != std::string_view::npos; ++i) {
    start = text.find('\n', start);
    if (start != std::string_view::npos) ++start;
  }
  if (start == std::string_view::npos) return {};
  auto line = text.substr(start, text.find('\n', start) - start);
  while (!line.empty() && (line.front() == ' ' || line.front() == '\t')) line.remove_prefix(1);
  return std::string(line.substr(0, 120));
}

// Checks values field by field and fills defaults; every error names the field path.
class Validator {
 public:
  Validator(std::string_view source, std::filesystem::path base_dir)
      : source_(source), base_dir_(std::move(base_dir)) {}

  void scene(v1::Scene& s) {
    if (s.name().empty()) s.set_name("unnamed");
    if (s.objects().empty()) fail("objects", "a scene needs at least one deformable object");
    std::set<std::string> names;
    for (int i = 0; i < s.objects_size(); ++i) {
      auto& o = *s.mutable_objects(i);
      const std::string path = "objects[" + std::to_string(i) + "]";
      object(o, path);
      if (!names.insert(o.name()).second)
        fail(path + ".name", "duplicate object name '" + o.name() + "'");
    }
    for (int i = 0; i < s.objects_size(); ++i) {
      const auto& o = s.objects(i);
      const std::string path = "objects[" + std::to_string(i) + "]";
      if (o.bound_to().empty()) continue;
      if (o.bound_to() == o.name()) fail(path + ".bound_to", "an object cannot be bound to itself");
      if (!names.contains(o.bound_to())) {
        fail(path + ".bound_to", "no object named '" + o.bound_to() + "'");
      }
    }
    if (!s.has_tool()) fail("tool", "a scene needs a tool");
    tool(*s.mutable_tool(), names);
    tool_pairs(s.tool(), names);
    methods(*s.mutable_methods());
    backtracking(*s.mutable_backtracking());
    timing(*s.mutable_timing());
    if (s.integrator() == v1::INTEGRATOR_UNSPECIFIED) s.set_integrator(v1::IMPLICIT_EULER);
    solver(*s.mutable_solver());
    vec(s.gravity(), "gravity");
  }

 private:
  void solver(v1::Solver& s) const {
    if (s.preconditioner() == v1::PRECONDITIONER_UNSPECIFIED) s.set_preconditioner(v1::TWO_LEVEL);
    if (!s.has_cg_tolerance()) s.set_cg_tolerance(1e-2);
    finite(s.cg_tolerance(), "solver.cg_tolerance");
    if (!(s.cg_tolerance() > 0 && s.cg_tolerance() < 1)) {
      fail("solver.cg_tolerance", "must be in (0, 1) (got " + str(s.cg_tolerance()) + ")");
    }
    if (!s.has_coarse_nodes_per_aggregate()) s.set_coarse_nodes_per_aggregate(50);
    if (s.coarse_nodes_per_aggregate() < 4) {
      fail("solver.coarse_nodes_per_aggregate",
           "must be >= 4 (got " + std::to_string(s.coarse_nodes_per_aggregate()) + ")");
    }
    if (!s.has_coarse_rotations()) s.set_coarse_rotations(true);
    if (!s.has_coarse_refresh_steps()) s.set_coarse_refresh_steps(25);
    if (s.coarse_refresh_steps() < 1) {
      fail("solver.coarse_refresh_steps",
           "must be >= 1 (got " + std::to_string(s.coarse_refresh_steps()) + ")");
    }
    if (!s.has_sleeping()) s.set_sleeping(true);
    if (!s.has_sleep_velocity_m_s()) s.set_sleep_velocity_m_s(1e-6);
    positive(s.sleep_velocity_m_s(), "solver.sleep_velocity_m_s");
    if (!s.has_sleep_force_n()) s.set_sleep_force_n(1e-6);
    positive(s.sleep_force_n(), "solver.sleep_force_n");
    if (!s.has_sleep_steps()) s.set_sleep_steps(10);
    if (s.sleep_steps() < 1) {
      fail("solver.sleep_steps", "must be >= 1 (got " + std::to_string(s.sleep_steps()) + ")");
    }
    if (s.has_step_budget_fraction()) {
      finite(s.step_budget_fraction(), "solver.step_budget_fraction");
      if (!(s.step_budget_fraction() >= 0 && s.step_budget_fraction() < 1)) {
        fail("solver.step_budget_fraction",
             "must be in [0, 1) (got " + str(s.step_budget_fraction()) + ")");
      }
    }
  }

  // tool.touches: names of existing objects, each once.
  void tool_pairs(const v1::Tool& t, const std::set<std::string>& names) const {
    std::set<std::string> seen;
    for (int i = 0; i < t.touches_size(); ++i) {
      const std::string field = "tool.touches[" + std::to_string(i) + "]";
      const std::string& name = t.touches(i);
      if (!names.contains(name)) {
        std::string known;
        for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
        fail(field, "no object named '" + name + "' (objects: " + known + ")");
      }
      if (!seen.insert(name).second) fail(field, "'" + name + "' is named twice");
    }
  }

  [[noreturn]] void fail(const std::string& field, const std::string& why) const {
    throw SceneError(std::string(source_) + ": " + field + ": " + why);
  }

  static std::string str(double v) {
    std::ostringstream out;
    out << v;
    return out.str();
  }

  void finite(double v, const std::string& field) const {
    if (!std::isfinite(v)) fail(field, "must be a finite number (got " + str(v) + ")");
  }
  void positive(double v, const std::string& field) const {
    finite(v, field);
    if (!(v > 0)) fail(field, "must be > 0 (got " + str(v) + ")");
  }
  void non_negative(double v, const std::string& field) const {
    finite(v, field);
    if (v < 0) fail(field, "must be >= 0 (got " + str(v) + ")");
  }
  void vec(const v1::Vec3& v, const std::string& field) const {
    finite(v.x(), field + ".x");
    finite(v.y(), field + ".y");
    finite(v.z(), field + ".z");
  }

  // Resolves a mesh path against the scene's folder; the file must exist.
  std::string mesh_file(const std::string& name, const std::string& field) const {
    if (name.empty()) fail(field, "a mesh file is required");
    std::filesystem::path p(name);
    if (p.is_relative()) p = base_dir_ / p;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(p, ec))
      fail(field, "mesh file '" + p.string() + "' not found");
    return std::filesystem::weakly_canonical(p).string();
  }

  void object(v1::DeformableObject& o, const std::string& path) const {
    if (o.name().empty()) fail(path + ".name", "every object needs a name");
    o.set_mesh(mesh_file(o.mesh(), path + ".mesh"));
    if (!o.has_mesh_scale()) o.set_mesh_scale(1.0);
    positive(o.mesh_scale(), path + ".mesh_scale");
    if (!o.has_material()) fail(path + ".material", "a deformable object needs a material");
    if (o.model() == v1::TISSUE_MODEL_UNSPECIFIED) o.set_model(v1::MASS_POINT);
    if (o.model() == v1::COROTATIONAL_FEM) {
      const auto& m = o.material();
      for (const auto& [has, name] : {std::pair{m.has_distance_scale(), "distance_scale"},
                                      std::pair{m.has_area_scale(), "area_scale"},
                                      std::pair{m.has_volume_scale(), "volume_scale"}}) {
        if (has) {
          fail(path + ".material." + name,
               "applies to MASS_POINT objects only (this object's model is COROTATIONAL_FEM, "
               "which uses youngs_modulus_pa and poisson_ratio as they are)");
        }
      }
    }
    material(*o.mutable_material(), path + ".material");
    for (int i = 0; i < o.fixed_regions_size(); ++i) {
      const auto& b = o.fixed_regions(i);
      const std::string bp = path + ".fixed_regions[" + std::to_string(i) + "]";
      vec(b.min(), bp + ".min");
      vec(b.max(), bp + ".max");
      if (b.min().x() > b.max().x() || b.min().y() > b.max().y() || b.min().z() > b.max().z()) {
        fail(bp, "min must not exceed max on any axis");
      }
    }
    non_negative(o.bind_distance(), path + ".bind_distance");
    if (!o.bound_to().empty())
      positive(o.bind_stiffness_n_per_m(), path + ".bind_stiffness_n_per_m");
  }

  void material(v1::MassPointMaterial& m, const std::string& path) const {
    positive(m.density_kg_m3(), path + ".density_kg_m3");
    positive(m.youngs_modulus_pa(), path + ".youngs_modulus_pa");
    finite(m.poisson_ratio(), path + ".poisson_ratio");
    if (m.poisson_ratio() < 0 || m.poisson_ratio() >= 0.5) {
      fail(path + ".poisson_ratio", "must be in [0, 0.5) (got " + str(m.poisson_ratio()) + ")");
    }
    non_negative(m.damping_s(), path + ".damping_s");
    if (!m.has_distance_scale()) m.set_distance_scale(1.0);
    if (!m.has_area_scale()) m.set_area_scale(1.0);
    if (!m.has_volume_scale()) m.set_volume_scale(1.0);
    non_negative(m.distance_scale(), path + ".distance_scale");
    non_negative(m.area_scale(), path + ".area_scale");
    non_negative(m.volume_scale(), path + ".volume_scale");
  }

  void tool(v1::Tool& t, const std::set<std::string>& object_names) const {
    if (t.name().empty()) t.set_name("tool");
    if (object_names.contains(t.name()))
      fail("tool.name", "'" + t.name() + "' is also an object's name");
    t.set_mesh(mesh_file(t.mesh(), "tool.mesh"));
    if (!t.has_mesh_scale()) t.set_mesh_scale(1.0);
    positive(t.mesh_scale(), "tool.mesh_scale");
    positive(t.radius(), "tool.radius");
    vec(t.start(), "tool.start");
  }

  void methods(v1::Methods& m) const {
    // The paper's system: contact-surface deformation with insert-spring force.
    if (m.deformation() == v1::DEFORMATION_UNSPECIFIED) {
      m.set_deformation(v1::DEFORMATION_CONTACT_SURFACE);
    }
    if (m.force() == v1::FORCE_UNSPECIFIED) m.set_force(v1::FORCE_INSERT_SPRING);
    positive(m.penalty_stiffness_n_per_m(), "methods.penalty_stiffness_n_per_m");
    if (!m.has_insert_spring_stiffness_n_per_m()) m.set_insert_spring_stiffness_n_per_m(20);
    positive(m.insert_spring_stiffness_n_per_m(), "methods.insert_spring_stiffness_n_per_m");
    if (!m.has_insert_spring_release_distance()) m.set_insert_spring_release_distance(0.001);
    positive(m.insert_spring_release_distance(), "methods.insert_spring_release_distance");
    if (!m.has_insert_spring_max_springs()) m.set_insert_spring_max_springs(256);
    if (m.insert_spring_max_springs() < 1 || m.insert_spring_max_springs() > 4096) {
      fail("methods.insert_spring_max_springs",
           "must be in [1, 4096] (got " + std::to_string(m.insert_spring_max_springs()) + ")");
    }
  }

  void backtracking(v1::Backtracking& b) const {
    if (b.step_amount() == 0) b.set_step_amount(10);
    if (b.step_amount() < 1 || b.step_amount() > 60) {
      fail("backtracking.step_amount",
           "must be in [1, 60] (got " + std::to_string(b.step_amount()) + ")");
    }
    if (b.epsilon() == 0) b.set_epsilon(1e-4);
    finite(b.epsilon(), "backtracking.epsilon");
    if (!(b.epsilon() > 0 && b.epsilon() < 1)) {
      fail("backtracking.epsilon", "must be in (0, 1) (got " + str(b.epsilon()) + ")");
    }
  }

  void timing(v1::Timing& t) const {
    positive(t.server_rate_hz(), "timing.server_rate_hz");
    if (t.server_rate_hz() < 250) {
      fail("timing.server_rate_hz", "must be >= 250 Hz so haptic feedback stays fresh (got " +
                                        str(t.server_rate_hz()) + ")");
    }
    // Upper bounds so derived integers stay representable (tests/fuzz/regressions/scene/): the
    // networked server's period is whole nanoseconds (0 above 2 GHz, then a division by zero in
    // its schedule) and the simulation keeps the sub-step count in an int.
    if (t.server_rate_hz() > 1e6) {
      fail("timing.server_rate_hz", "must be <= 1e6 Hz (got " + str(t.server_rate_hz()) + ")");
    }
    positive(t.tissue_dt_s(), "timing.tissue_dt_s");
    // The server period must hold a whole number of tissue steps: no remainder-time division, so
    // runs are deterministic (docs/ARCHITECTURE.md).
    const double period = 1.0 / t.server_rate_hz();
    const double ratio = period / t.tissue_dt_s();
    if (ratio > 1e6) {
      fail("timing.tissue_dt_s", "at most 1e6 tissue steps per server step (got " + str(ratio) +
                                     " with tissue_dt_s " + str(t.tissue_dt_s()) + " s)");
    }
    if (ratio < 1 - 1e-9 || std::abs(ratio - std::round(ratio)) > 1e-6 * ratio) {
      fail("timing.tissue_dt_s", "the server period (" + str(period) +
                                     " s) must be a whole multiple of the tissue step (got " +
                                     str(t.tissue_dt_s()) + " s)");
    }
  }

  std::string_view source_;
  std::filesystem::path base_dir_;
};

}  // namespace

v1::Scene parse_scene(std::string_view text, std::string_view source_name,
                      const std::filesystem::path& base_dir) {
  v1::Scene scene;
  google::protobuf::TextFormat::Parser parser;
  FirstError errors;
  parser.RecordErrorsTo(&errors);  // unknown fields are errors: the parser's default
  if (!parser.ParseFromString(std::string(text), &scene)) {
    std::string message =
        std::string(source_name) + ":" +
        (errors.message().empty() ? std::string(" cannot parse") : errors.message());
    if (errors.line() >= 0) message += " (line: '" + line_of(text, errors.line()) + "')";
    throw SceneError(message);
  }
  Validator(source_name, base_dir).scene(scene);
  return scene;
}

v1::Scene load_scene(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw SceneError(file.string() + ": cannot open scene file");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_scene(text.str(), file.string(), file.parent_path());
}

double step_budget_s(const v1::Scene& scene, bool real_time) {
  const v1::Solver& given = scene.solver();
  const double fraction = given.has_step_budget_fraction() ? given.step_budget_fraction()
                          : real_time                      ? kRealTimeBudgetFraction
                                                           : 0.0;
  const double period = 1.0 / scene.timing().server_rate_hz();
  // The sub-step count as loop::Simulation takes it.
  const double substeps = std::max(1.0, std::round(period / scene.timing().tissue_dt_s()));
  return fraction * period / substeps;
}

}  // namespace hvss::scene
