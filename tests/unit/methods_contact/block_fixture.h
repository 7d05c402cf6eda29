#pragma once
// A tissue block made in code for the contact-method tests: nx x ny x nz cubes of edge h, each
// split into 6 tetrahedra around its main diagonal (Kuhn / Freudenthal, conforming because every
// cube uses the same diagonal), bottom face fixed, top face at z = nz h. Surfaces come from
// hvss::mesh::extract_boundary, contacts from a CollisionWorld over them, as in the server.

#include "common/mesh/boundary_surface.h"
#include "common/mesh/tet_mesh.h"
#include "hvss/v1/scene.pb.h"
#include "server/collision/collision_world.h"
#include "server/deformation/contact_frame.h"
#include "server/scene/tissue_scene.h"
#include "server/tissue/mass_point_model.h"

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>
#include <vector>

namespace hvss::contact_testing {

inline mesh::TetMesh block_mesh(int nx, int ny, int nz, double h) {
  mesh::TetMesh m;
  const auto id = [&](int i, int j, int k) {
    return static_cast<mesh::Index>((k * (ny + 1) + j) * (nx + 1) + i);
  };
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) m.points.emplace_back(h * i, h * j, h * k);
  const std::array<std::array<int, 3>, 6> paths = {
      {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
  for (int k = 0; k < nz; ++k) {
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        for (const auto& path : paths) {
          std::array<int, 3> at = {i, j, k};
          mesh::Tet t{};
          t[0] = id(at[0], at[1], at[2]);
          for (int s = 0; s < 3; ++s) {
            ++at[path[s]];
            t[s + 1] = id(at[0], at[1], at[2]);
          }
          if (mesh::signed_volume(m.points[t[0]], m.points[t[1]], m.points[t[2]], m.points[t[3]]) <
              0) {
            std::swap(t[2], t[3]);
          }
          m.tets.push_back(t);
        }
      }
    }
  }
  return m;
}

// Kidney-class soft tissue (10 kPa, nu 0.45), bottom fixed.
inline scene::TissueScene block_scene(int nx, int ny, int nz, double h, double tool_radius) {
  tissue::BodySpec body;
  body.name = "block";
  body.mesh = block_mesh(nx, ny, nz, h);
  const auto boundary = mesh::extract_boundary(body.mesh);
  body.surface = boundary.triangles;
  body.material = {1050, 10e3, 0.45, 0.01};
  for (int i = 0; i < static_cast<int>(body.mesh.points.size()); ++i) {
    if (body.mesh.points[i].z() < 1e-12) body.fixed_nodes.push_back(i);
  }
  const auto triangles = body.surface;
  tissue::MassPointModel model({std::move(body)}, {}, tissue::IntegratorKind::implicit_euler);
  collision::CollisionWorld world;
  world.add_surface("block", model.positions(), triangles);
  scene::SurfaceTable surfaces{{"block", 0, triangles}};
  scene::ToolShape tool;
  tool.radius = tool_radius;
  tool.start = Eigen::Vector3d(nx * h / 2, ny * h / 2, nz * h + 2 * tool_radius);
  return {std::move(model), std::move(world), std::move(surfaces), std::move(tool)};
}

// The frame the server would hand over for a tool at `centre`, positions set.
inline deformation::ContactFrame frame_at(const scene::TissueScene& t,
                                          const Eigen::Vector3d& centre) {
  deformation::ContactFrame f{centre, t.tool.radius, std::nullopt,
                              t.world.sphere_contacts(centre, t.tool.radius), &t.surfaces};
  f.positions = t.model.positions();
  return f;
}

inline v1::Scene methods_scene(v1::DeformationMethod deformation, v1::ForceMethod force,
                               double stiffness = 300) {
  v1::Scene s;
  s.mutable_methods()->set_deformation(deformation);
  s.mutable_methods()->set_force(force);
  s.mutable_methods()->set_penalty_stiffness_n_per_m(stiffness);
  s.mutable_backtracking()->set_step_amount(10);
  s.mutable_backtracking()->set_epsilon(1e-4);
  s.mutable_timing()->set_server_rate_hz(500);
  s.mutable_timing()->set_tissue_dt_s(0.002);
  return s;
}

// Independent brute-force check: deepest penetration of any node and any surface face into the
// sphere (the triangle distance by dense barycentric sampling refined by the exact closest point
// is overkill; the exact point-triangle distance below is Ericson's, reimplemented naively).
inline double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                      const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  // Minimise over the triangle by projecting onto the plane and, if outside, onto the edges.
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const double area2 = n.squaredNorm();
  if (area2 > 0) {
    const Eigen::Vector3d q = p - (p - a).dot(n) / area2 * n;
    const double u = (b - q).cross(c - q).dot(n) / area2;
    const double v = (c - q).cross(a - q).dot(n) / area2;
    const double w = 1 - u - v;
    if (u >= 0 && v >= 0 && w >= 0) return (p - q).norm();
  }
  const auto segment = [&](const Eigen::Vector3d& s, const Eigen::Vector3d& e) {
    const Eigen::Vector3d d = e - s;
    const double t =
        d.squaredNorm() > 0 ? std::clamp((p - s).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
    return (p - (s + t * d)).norm();
  };
  return std::min({segment(a, b), segment(b, c), segment(c, a)});
}

struct Penetration {
  double node = -1e300, face = -1e300;  // deepest (negative: clear by that much)
  double max() const { return std::max(node, face); }
};
inline Penetration brute_penetration(const scene::TissueScene& t, const Eigen::Vector3d& centre) {
  Penetration out;
  const auto x = t.model.positions();
  const double r = t.tool.radius;
  for (const auto& p : x) out.node = std::max(out.node, r - (p - centre).norm());
  for (const auto& s : t.surfaces) {
    for (const auto& tri : s.triangles) {
      out.face =
          std::max(out.face, r - point_triangle_distance(centre, x[tri[0]], x[tri[1]], x[tri[2]]));
    }
  }
  return out;
}

}  // namespace hvss::contact_testing
