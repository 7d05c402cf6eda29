#include "server/tissue/corotational_tet.h"

#include <Eigen/LU>

#include <stdexcept>

#include "common/mesh/tet_mesh.h"

namespace hvss::tissue {
namespace {

// Spreads a per-node-1..3 set of values g_j to four nodes with g_0 = -(g_1 + g_2 + g_3).
void spread(const std::array<Eigen::Vector3d, 3>& g, std::array<Eigen::Vector3d, 4>& out) {
  out[1] = g[0];
  out[2] = g[1];
  out[3] = g[2];
  out[0] = -(g[0] + g[1] + g[2]);
}

Eigen::Matrix3d cross_matrix(const Eigen::Vector3d& w) {
  Eigen::Matrix3d m;
  m << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return m;
}

}  // namespace

CorotationalTet CorotationalTet::make(const std::array<mesh::Index, 4>& nodes,
                                      const std::array<Eigen::Vector3d, 4>& rest, double mu,
                                      double lambda, double damping_s) {
  Eigen::Matrix3d dm;
  dm << rest[1] - rest[0], rest[2] - rest[0], rest[3] - rest[0];
  const double volume = dm.determinant() / 6;
  if (!(volume > 0)) {
    throw std::invalid_argument("corotational tetrahedron: rest volume must be positive");
  }
  const Eigen::Matrix3d inv = dm.inverse();
  CorotationalTet t{nodes, {}, volume, mu, lambda, damping_s, {}};
  for (int j = 0; j < 3; ++j) t.b[j] = inv.row(j).transpose();
  return t;
}

double CorotationalTet::forces(std::span<const Eigen::Vector3d> x,
                               std::span<const Eigen::Vector3d> v,
                               std::array<Eigen::Vector3d, 4>& f) const {
  const Evaluation e = evaluate(x);
  std::array<Eigen::Vector3d, 3> g;
  const Eigen::Matrix3d damping_stress = (damping * volume) * warped_stress(e.c, v);
  for (int j = 0; j < 3; ++j) g[j] = -volume * (e.p * b[j]) - damping_stress * e.c[j];
  spread(g, f);
  return e.energy;
}

void CorotationalTet::exact_force_differential(std::span<const Eigen::Vector3d> x,
                                               std::span<const Eigen::Vector3d> dx,
                                               std::array<Eigen::Vector3d, 4>& df) const {
  const Eigen::Matrix3d f = deformation_gradient(x);
  const Eigen::Matrix3d r = rotation(f);
  Eigen::Matrix3d s = r.transpose() * f;
  s = (0.5 * (s + s.transpose())).eval();
  const Eigen::Matrix3d eps = s - Eigen::Matrix3d::Identity();
  Eigen::Matrix3d sigma = (2 * mu) * eps;
  sigma.diagonal().array() += lambda * eps.trace();
  // dF, G = R^T dF; R^T dR = [w]x from the skew part of dS = G - [w]x S being zero.
  const Eigen::Matrix3d g = r.transpose() * deformation_gradient(dx);
  const Eigen::Matrix3d skew2 = g - g.transpose();
  const Eigen::Vector3d axial(skew2(2, 1), skew2(0, 2), skew2(1, 0));
  const Eigen::Matrix3d m = s.trace() * Eigen::Matrix3d::Identity() - s;
  const Eigen::Vector3d w = m.inverse() * axial;
  const Eigen::Matrix3d wx = cross_matrix(w);
  const Eigen::Matrix3d ds = 0.5 * (g + g.transpose()) - 0.5 * (wx * s - s * wx);
  Eigen::Matrix3d dsigma = (2 * mu) * ds;
  dsigma.diagonal().array() += lambda * ds.trace();
  const Eigen::Matrix3d dp = r * (wx * sigma + dsigma);
  std::array<Eigen::Vector3d, 3> out;
  for (int j = 0; j < 3; ++j) out[j] = -volume * (dp * b[j]);
  spread(out, df);
}

void CorotationalTet::warped_force_differential(std::span<const Eigen::Vector3d> x,
                                                std::span<const Eigen::Vector3d> dx,
                                                std::array<Eigen::Vector3d, 4>& df) const {
  const Evaluation e = evaluate(x);
  const Eigen::Matrix3d sigma = warped_stress(e.c, dx);
  std::array<Eigen::Vector3d, 3> out;
  for (int j = 0; j < 3; ++j) out[j] = -volume * (sigma * e.c[j]);
  spread(out, df);
}

}  // namespace hvss::tissue
