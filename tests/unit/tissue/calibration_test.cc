// The material calibration (material_calibration.h): a uniformly strained block stores the
// linear-elastic energy within a documented factor, and the calibration is dimensionally right.

#include <gtest/gtest.h>

#include <cstdio>

#include "server/tissue/mass_point_model.h"
#include "server/tissue/material_calibration.h"
#include "tests/unit/tissue/tissue_test_util.h"

namespace hvss::tissue {
namespace {

// The documented factor (docs/RESULTS.md, material_calibration.h): the effective
// modulus of the structured test mesh is within [1/2, 2] of the continuum value.
constexpr double kFactor = 2.0;

// Energy stored by the model under the affine strain x = (I + eps) X, over the continuum energy
// V (mu eps:eps + lambda/2 tr(eps)^2).
double energy_ratio(const Material& mat, const Eigen::Matrix3d& eps, double scale) {
  std::vector<BodySpec> bodies = {
      testing::box_body("block", 10, 6, 3, Eigen::Vector3d(0.11, 0.06, 0.03) * scale, mat)};
  MassPointModel m(bodies, {}, IntegratorKind::implicit_euler);
  for (int i = 0; i < m.node_count(); ++i) {
    m.move_node(i, m.rest_positions()[i] + eps * m.rest_positions()[i]);
  }
  const LameParameters l = lame_parameters(mat);
  const double volume = 0.11 * 0.06 * 0.03 * scale * scale * scale;
  const double continuum = volume * (l.mu * (eps.array() * eps.array()).sum() +
                                     0.5 * l.lambda * eps.trace() * eps.trace());
  return m.potential_energy() / continuum;
}

struct Strains {
  Eigen::Matrix3d uniaxial_stress, shear, hydrostatic;
};

Strains small_strains(double nu) {
  const double e = 1e-4;
  Strains s;
  s.uniaxial_stress = Eigen::Vector3d(e, -nu * e, -nu * e).asDiagonal();
  s.shear.setZero();
  s.shear(0, 1) = s.shear(1, 0) = e;
  s.hydrostatic = e * Eigen::Matrix3d::Identity();
  return s;
}

TEST(TissueCalibration, UniformlyStretchedBlockStoresTheElasticEnergyWithinTheFactor) {
  for (double nu : {0.3, 0.45, 0.49}) {
    Material mat{1050, 10e3, nu, 0};
    const Strains s = small_strains(nu);
    const double uni = energy_ratio(mat, s.uniaxial_stress, 1);  // effective E / E
    const double shear = energy_ratio(mat, s.shear, 1);          // effective mu / mu
    const double bulk = energy_ratio(mat, s.hydrostatic, 1);     // effective K / K
    std::printf("nu %.2f: effective E/E %.3f, mu/mu %.3f, K/K %.3f\n", nu, uni, shear, bulk);
    EXPECT_GT(uni, 1 / kFactor);
    EXPECT_LT(uni, kFactor);
    EXPECT_GT(shear, 1 / kFactor);
    EXPECT_LT(shear, kFactor);
    EXPECT_GT(bulk, 1 / kFactor);
    EXPECT_LT(bulk, kFactor);
  }
}

TEST(TissueCalibration, StiffnessIsAnEnergyScalingWithModulusAndVolume) {
  // k [J] = modulus x volume: the stored energy density of a strain is independent of the mesh
  // size and linear in E.
  Material mat{1050, 10e3, 0.45, 0};
  const Eigen::Matrix3d eps = small_strains(0.45).uniaxial_stress;
  EXPECT_NEAR(energy_ratio(mat, eps, 1), energy_ratio(mat, eps, 10), 1e-6);
  EXPECT_NEAR(energy_ratio(mat, eps, 1), energy_ratio(mat, eps, 0.1), 1e-6);
  Material stiff = mat;
  stiff.youngs_modulus *= 100;
  EXPECT_NEAR(energy_ratio(mat, eps, 1), energy_ratio(stiff, eps, 1), 1e-6);

  EXPECT_DOUBLE_EQ(distance_stiffness(mat, 2e-6), 2 * distance_stiffness(mat, 1e-6));
  EXPECT_DOUBLE_EQ(volume_stiffness(mat, 2e-6), 2 * volume_stiffness(mat, 1e-6));
  EXPECT_NEAR(area_stiffness(mat, 4e-4), 8 * area_stiffness(mat, 1e-4), 1e-15);
  Material scaled = mat;
  scaled.distance_scale = 3;
  scaled.volume_scale = 0;
  EXPECT_DOUBLE_EQ(distance_stiffness(scaled, 1e-6), 3 * distance_stiffness(mat, 1e-6));
  EXPECT_EQ(volume_stiffness(scaled, 1e-6), 0);
}

TEST(TissueCalibration, LameParameters) {
  const LameParameters l = lame_parameters({1000, 10e3, 0.25, 0});
  EXPECT_DOUBLE_EQ(l.mu, 4000);
  EXPECT_DOUBLE_EQ(l.lambda, 4000);  // nu = 1/4 is the Cauchy solid: no volume stiffness needed
  EXPECT_EQ(volume_stiffness({1000, 10e3, 0.25, 0}, 1e-6), 0);
  EXPECT_THROW(lame_parameters({1000, -1, 0.3, 0}), std::invalid_argument);
  EXPECT_THROW(lame_parameters({1000, 1, 0.5, 0}), std::invalid_argument);
}

}  // namespace
}  // namespace hvss::tissue
