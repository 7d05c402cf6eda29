// Gradients of the three Teschner constraints against central finite differences.

#include <gtest/gtest.h>

#include <random>

#include "server/tissue/area_constraint.h"
#include "server/tissue/distance_constraint.h"
#include "server/tissue/volume_constraint.h"
#include "tests/unit/tissue/tissue_test_util.h"

namespace hvss::tissue {
namespace {

// dC/dx_a[d] by central differences, compared with the analytic gradient.
template <class Constraint, std::size_t N = Constraint::kNodes>
void expect_gradient_matches(const Constraint& c, std::vector<Eigen::Vector3d> x) {
  std::array<Eigen::Vector3d, N> g;
  c.evaluate(x, g);
  double scale = 0;
  for (const auto& v : g) scale = std::max(scale, v.norm());
  const double h = 1e-6;
  std::array<Eigen::Vector3d, N> unused;
  for (std::size_t a = 0; a < N; ++a) {
    for (int d = 0; d < 3; ++d) {
      const double x0 = x[c.nodes[a]][d];
      x[c.nodes[a]][d] = x0 + h;
      const double cp = c.evaluate(x, unused);
      x[c.nodes[a]][d] = x0 - h;
      const double cm = c.evaluate(x, unused);
      x[c.nodes[a]][d] = x0;
      EXPECT_NEAR(g[a][d], (cp - cm) / (2 * h), 1e-6 * scale) << "node " << a << " dim " << d;
    }
  }
}

std::vector<Eigen::Vector3d> random_points(std::mt19937& rng, int n) {
  std::vector<Eigen::Vector3d> x;
  for (int i = 0; i < n; ++i) x.push_back(testing::random_vector(rng, 0.01));
  return x;
}

TEST(TissueConstraints, DistanceGradientMatchesFiniteDifferences) {
  std::mt19937 rng(1);
  for (int trial = 0; trial < 50; ++trial) {
    auto x = random_points(rng, 2);
    DistanceConstraint c{{0, 1}, 0.004 + 0.01 * trial / 50.0, 3.0, 0.1};
    expect_gradient_matches(c, x);
  }
}

TEST(TissueConstraints, AreaGradientMatchesFiniteDifferences) {
  std::mt19937 rng(2);
  for (int trial = 0; trial < 50; ++trial) {
    auto x = random_points(rng, 3);
    AreaConstraint c{{0, 1, 2}, 2e-5, 3.0, 0.1};
    expect_gradient_matches(c, x);
  }
}

TEST(TissueConstraints, VolumeGradientMatchesFiniteDifferences) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    auto x = random_points(rng, 4);
    VolumeConstraint c{{0, 1, 2, 3}, 1e-7, 3.0, 0.1};
    expect_gradient_matches(c, x);
  }
}

TEST(TissueConstraints, ValuesAreZeroAtRestAndNormalised) {
  std::vector<Eigen::Vector3d> x = {{0, 0, 0}, {0.01, 0, 0}, {0, 0.01, 0}, {0, 0, 0.01}};
  std::array<Eigen::Vector3d, 2> g2;
  std::array<Eigen::Vector3d, 3> g3;
  std::array<Eigen::Vector3d, 4> g4;
  EXPECT_NEAR((DistanceConstraint{{0, 1}, 0.01, 1, 0}.evaluate(x, g2)), 0, 1e-14);
  EXPECT_NEAR((AreaConstraint{{0, 1, 2}, 0.5e-4, 1, 0}.evaluate(x, g3)), 0, 1e-12);
  EXPECT_NEAR((VolumeConstraint{{0, 1, 2, 3}, 1e-6 / 6, 1, 0}.evaluate(x, g4)), 0, 1e-12);
  // Doubling every length: C = 1 for a distance, 3 for an area, 7 for a volume.
  for (auto& p : x) p *= 2;
  EXPECT_NEAR((DistanceConstraint{{0, 1}, 0.01, 1, 0}.evaluate(x, g2)), 1, 1e-12);
  EXPECT_NEAR((AreaConstraint{{0, 1, 2}, 0.5e-4, 1, 0}.evaluate(x, g3)), 3, 1e-10);
  EXPECT_NEAR((VolumeConstraint{{0, 1, 2, 3}, 1e-6 / 6, 1, 0}.evaluate(x, g4)), 7, 1e-10);
}

TEST(TissueConstraints, DegenerateConfigurationsGiveZeroGradientNotNan) {
  std::vector<Eigen::Vector3d> x(4, Eigen::Vector3d(0.01, 0.02, 0.03));
  std::array<Eigen::Vector3d, 2> g2;
  std::array<Eigen::Vector3d, 3> g3;
  EXPECT_DOUBLE_EQ((DistanceConstraint{{0, 1}, 0.01, 1, 0}.evaluate(x, g2)), -1);
  EXPECT_TRUE(g2[0].isZero() && g2[1].isZero());
  EXPECT_DOUBLE_EQ((AreaConstraint{{0, 1, 2}, 1e-4, 1, 0}.evaluate(x, g3)), -1);
  for (const auto& g : g3) EXPECT_TRUE(g.isZero());
}

}  // namespace
}  // namespace hvss::tissue
