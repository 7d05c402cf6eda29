#pragma once
// The benchmark scene: a kidney-sized box (110 x 60 x 30 mm, 20 x 11 x 6 cells of 5 tetrahedra:
// 1764 points / 6600 tets, close to the paper's 1922 / 6538) with a 20 mm tumour cube
// (5 x 5 x 5 cells: 216 points / 625 tets, paper 206 / 583) embedded under its top face and
// bound to it node by node, its bottom face fixed (lying on its support), gravity, and a
// smoothly varying tool force on a few top-surface nodes. Until the real kidney mesh
// (scenes/meshes/kidney.msh) exists this stands in for it.

#include <Eigen/Core>

#include <cmath>
#include <numbers>
#include <vector>

#include "server/tissue/mass_point_model.h"
#include "tests/unit/tissue/tissue_test_util.h"

namespace hvss::tissue::bench {

struct KidneyScene {
  std::vector<BodySpec> bodies;
  std::vector<Binding> bindings;
  std::vector<int> tool_nodes;  // global indices of the nodes the tool pushes
};

inline Material kidney_material(double damping_s) { return {1050, 10e3, 0.45, damping_s}; }
inline Material tumour_material(double damping_s) { return {1050, 30e3, 0.45, damping_s}; }

inline KidneyScene make_kidney_scene(double damping_s) {
  KidneyScene s;
  s.bodies.push_back(
      testing::box_body("kidney", 20, 11, 6, {0.11, 0.06, 0.03}, kidney_material(damping_s)));
  s.bodies.push_back(testing::box_body("tumour", 5, 5, 5, {0.02, 0.02, 0.02},
                                       tumour_material(damping_s), {0.07, 0.02, 0.0099}));
  BodySpec& kidney = s.bodies[0];
  for (std::size_t i = 0; i < kidney.mesh.points.size(); ++i) {
    const Eigen::Vector3d& p = kidney.mesh.points[i];
    if (p.z() < 1e-9) {
      kidney.fixed_nodes.push_back(static_cast<mesh::Index>(i));
    }
    if (p.z() > 0.03 - 1e-9 && (p - Eigen::Vector3d(0.03, 0.03, 0.03)).norm() < 0.006) {
      s.tool_nodes.push_back(static_cast<int>(i));
    }
  }
  const auto& k = kidney.mesh;
  const auto& t = s.bodies[1].mesh;
  for (std::size_t n = 0; n < t.points.size(); ++n) {
    for (std::size_t tet = 0; tet < k.tets.size(); ++tet) {
      Eigen::Vector4d w;
      if (testing::barycentric(k, static_cast<mesh::Index>(tet), t.points[n], w)) {
        s.bindings.push_back(
            {1, static_cast<mesh::Index>(n), 0, static_cast<mesh::Index>(tet), w, 50.0});
        break;
      }
    }
  }
  return s;
}

// Gravity plus a tool force rising smoothly to 0.5 N (downward, shared by the tool nodes) and
// back once per second.
inline void apply_loads(MassPointModel& m, const KidneyScene& s, double t) {
  m.set_gravity({0, 0, -9.81});
  const double total = 0.5 * (0.5 - 0.5 * std::cos(2 * std::numbers::pi * t));
  for (int n : s.tool_nodes) {
    m.set_external_force(n, {0, 0, -total / static_cast<double>(s.tool_nodes.size())});
  }
}

}  // namespace hvss::tissue::bench
