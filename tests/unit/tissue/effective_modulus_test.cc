// What the (E, nu) -> Teschner calibration (material_calibration.h) gives on real meshes: the
// effective moduli of the mass-point model on the kidney mesh, the graded Hertz block and the
// structured test box, measured two ways, against the FEM tier, which must give exactly the
// continuum's (patch test).
//   affine:  every node on x = (I + eps) X; energy / continuum energy (an upper bound: the
//            network is not allowed to relax);
//   relaxed: surface nodes on the affine field, interior nodes free, at static equilibrium (the
//            effective modulus of the body under displacement boundary conditions).
// Strains: uniaxial stress (-> E), simple shear (-> mu), hydrostatic (-> K). Figures printed
// here are the ones in docs/RESULTS.md ("Calibration of the mass-point model").

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "common/mesh/boundary_surface.h"
#include "common/mesh/mesh_loader.h"
#include "server/tissue/implicit_euler_integrator.h"
#include "server/tissue/material_calibration.h"
#include "server/tissue/model_builder.h"
#include "tests/unit/tissue/tissue_test_util.h"

namespace hvss::tissue {
namespace {

struct Ratios {
  double affine, relaxed;
};

// Energy ratio of `model` under the strain eps, affine and relaxed.
Ratios energy_ratios(const mesh::TetMesh& m, TissueModelKind kind, const Eigen::Matrix3d& eps) {
  const Material mat = testing::soft_material();
  BodySpec b;
  b.name = "body";
  b.mesh = m;
  b.surface = mesh::extract_boundary(m).triangles;
  b.material = mat;
  b.model = kind;
  b.fixed_nodes = mesh::surface_nodes(mesh::extract_boundary(m));
  const std::vector<BodySpec> bodies{b};
  BuiltModel built = build_model(bodies, {});
  const Eigen::Vector3d centre = [&] {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& p : m.points) c += p;
    return Eigen::Vector3d(c / static_cast<double>(m.points.size()));
  }();
  for (auto& p : built.state.position) p += eps * (p - centre);
  double volume = 0;
  for (const auto& t : m.tets) {
    volume += std::abs(
        mesh::signed_volume(m.points[t[0]], m.points[t[1]], m.points[t[2]], m.points[t[3]]));
  }
  const LameParameters l = lame_parameters(mat);
  const double continuum =
      volume * (l.mu * eps.squaredNorm() + 0.5 * l.lambda * eps.trace() * eps.trace());
  Ratios r{};
  r.affine = built.constraints.energy(built.state.position) / continuum;
  // Static equilibrium of the interior: implicit Euler with a step so long that the mass term
  // vanishes is a Newton step (fixed = surface nodes stay on the affine field).
  ImplicitSolverOptions o;
  o.cg_tolerance = 1e-10;
  o.cg_force_floor = 0;
  o.cg_max_iterations = 20000;
  o.preconditioner = ImplicitSolverOptions::Preconditioner::block_jacobi;
  ImplicitEulerIntegrator integrator(o);
  Loads loads;
  loads.external.assign(built.state.position.size(), Eigen::Vector3d::Zero());
  for (int k = 0; k < 6; ++k) {
    integrator.step(built.constraints, built.state, loads, 1e3);
    for (auto& v : built.state.velocity) v.setZero();
  }
  r.relaxed = built.constraints.energy(built.state.position) / continuum;
  return r;
}

struct Moduli {
  Ratios e, mu, k;
};

Moduli measure(const mesh::TetMesh& m, TissueModelKind kind) {
  const double nu = testing::soft_material().poisson_ratio, s = 1e-4;
  const Eigen::Matrix3d uni = Eigen::Vector3d(s, -nu * s, -nu * s).asDiagonal();
  Eigen::Matrix3d shear = Eigen::Matrix3d::Zero();
  shear(0, 1) = shear(1, 0) = s;
  const Eigen::Matrix3d hydro = s * Eigen::Matrix3d::Identity();
  return {energy_ratios(m, kind, uni), energy_ratios(m, kind, shear),
          energy_ratios(m, kind, hydro)};
}

void report(const std::string& name, const Moduli& mp, const Moduli& fem) {
  std::printf(
      "%s: mass point affine E %.3f mu %.3f K %.3f | relaxed E %.3f mu %.3f K %.3f || FEM "
      "relaxed E %.4f mu %.4f K %.4f\n",
      name.c_str(), mp.e.affine, mp.mu.affine, mp.k.affine, mp.e.relaxed, mp.mu.relaxed,
      mp.k.relaxed, fem.e.relaxed, fem.mu.relaxed, fem.k.relaxed);
}

void expect_measured(const mesh::TetMesh& m, const std::string& name) {
  const Moduli mp = measure(m, TissueModelKind::mass_point);
  const Moduli fem = measure(m, TissueModelKind::corotational_fem);
  report(name, mp, fem);
  // The FEM tier is the continuum under any affine field, relaxed or not (patch test).
  for (const Ratios& r : {fem.e, fem.mu, fem.k}) {
    EXPECT_NEAR(r.affine, 1, 1e-6) << name;
    EXPECT_NEAR(r.relaxed, 1, 1e-6) << name;
  }
  // The mass points: within the documented factor (material_calibration.h), and relaxing
  // never stores more than the affine field (the affine field is one admissible state).
  for (const Ratios& r : {mp.e, mp.mu, mp.k}) {
    EXPECT_GT(r.relaxed, 0.5) << name;
    EXPECT_LT(r.affine, 2.0) << name;
    EXPECT_LE(r.relaxed, r.affine * (1 + 1e-9)) << name;
  }
}

mesh::TetMesh scene_mesh(const std::string& file, double scale) {
  mesh::TetMesh m = mesh::load_mesh(std::string(HVSS_SOURCE_DIR) + "/scenes/meshes/" + file).mesh;
  for (auto& p : m.points) p *= scale;
  return m;
}

TEST(EffectiveModulus, KidneyMesh) { expect_measured(scene_mesh("kidney.msh", 1e-3), "kidney"); }

TEST(EffectiveModulus, GradedHertzBlockMesh) {
  expect_measured(scene_mesh("hertz_block_test.msh", 1e-3), "hertz_block_test");
}

TEST(EffectiveModulus, StructuredBox) {
  expect_measured(testing::make_box_mesh(10, 6, 3, {0.11, 0.06, 0.03}), "box 5-tet cells");
}

}  // namespace
}  // namespace hvss::tissue
