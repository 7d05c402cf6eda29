#include "server/scene/binding_finder.h"

#include <Eigen/Dense>

#include <limits>

namespace hvss::scene {
namespace {

// Barycentric coordinates of p in tetrahedron (a, b, c, d).
Eigen::Vector4d barycentric(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                            const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                            const Eigen::Vector3d& d) {
  Eigen::Matrix3d m;
  m << b - a, c - a, d - a;
  const Eigen::Vector3d w = m.inverse() * (p - a);
  return {1 - w.sum(), w.x(), w.y(), w.z()};
}

}  // namespace

std::vector<tissue::Binding> find_bindings(const mesh::TetMesh& bound, const mesh::TetMesh& target,
                                           const BindingRequest& request) {
  std::vector<tissue::Binding> out;
  // Brute force over target tetrahedra: runs once at scene build (~10^6 small solves).
  for (mesh::Index n = 0; n < static_cast<mesh::Index>(bound.points.size()); ++n) {
    const Eigen::Vector3d& p = bound.points[n];
    double best_distance = std::numeric_limits<double>::infinity();
    tissue::Binding best{};
    for (mesh::Index t = 0; t < static_cast<mesh::Index>(target.tets.size()); ++t) {
      const auto& tet = target.tets[t];
      const auto& a = target.points[tet[0]];
      const auto& b = target.points[tet[1]];
      const auto& c = target.points[tet[2]];
      const auto& d = target.points[tet[3]];
      // Cheap reject: farther than the tet's bounding radius plus the allowed gap.
      const Eigen::Vector3d centre = (a + b + c + d) / 4;
      const double radius = std::max(
          {(a - centre).norm(), (b - centre).norm(), (c - centre).norm(), (d - centre).norm()});
      if ((p - centre).norm() > radius + request.max_distance) continue;
      const Eigen::Vector4d w = barycentric(p, a, b, c, d);
      // Distance to the tet, approximated by clamping to its nearest face region (exact inside,
      // close for the small gaps that binding accepts); picks the tet to bind to.
      Eigen::Vector4d clamped = w.cwiseMax(0.0);
      clamped /= clamped.sum();
      const Eigen::Vector3d q = clamped[0] * a + clamped[1] * b + clamped[2] * c + clamped[3] * d;
      const double distance = (p - q).norm();
      if (distance < best_distance) {
        best_distance = distance;
        // The spring keeps the unclamped (possibly slightly extrapolated) weights, so that
        // sum w_i x_i = x_n holds exactly at rest: a zero-length spring that starts at rest.
        best = {request.bound_body, n, request.target_body, t, w, request.stiffness};
      }
    }
    if (best_distance <= request.max_distance) out.push_back(best);
  }
  return out;
}

}  // namespace hvss::scene
