#include "server/tissue/model_builder.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <tuple>

#include "server/tissue/material_calibration.h"

namespace hvss::tissue {
namespace {

[[noreturn]] void fail(const BodySpec& b, const std::string& what) {
  throw std::invalid_argument("tissue body '" + b.name + "': " + what);
}

struct Edge {
  mesh::Index a, b;
  double volume;
};

// Unique edges of the tetrahedra with the total volume of the tetrahedra around each.
std::vector<Edge> tet_edges(const mesh::TetMesh& m, std::span<const double> tet_volume) {
  static constexpr int kPairs[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
  std::vector<Edge> all;
  all.reserve(m.tets.size() * 6);
  for (std::size_t t = 0; t < m.tets.size(); ++t) {
    for (const auto& p : kPairs) {
      const mesh::Index a = m.tets[t][p[0]], b = m.tets[t][p[1]];
      all.push_back({std::min(a, b), std::max(a, b), tet_volume[t]});
    }
  }
  std::sort(all.begin(), all.end(),
            [](const Edge& x, const Edge& y) { return std::tie(x.a, x.b) < std::tie(y.a, y.b); });
  std::vector<Edge> unique;
  for (const Edge& e : all) {
    if (!unique.empty() && unique.back().a == e.a && unique.back().b == e.b) {
      unique.back().volume += e.volume;
    } else {
      unique.push_back(e);
    }
  }
  return unique;
}

void add_body(const BodySpec& body, int offset, BuiltModel& out) {
  const mesh::TetMesh& m = body.mesh;
  const Material& mat = body.material;
  lame_parameters(mat);  // validates E and nu
  if (!(mat.density > 0) || !(mat.damping_s >= 0)) fail(body, "need density > 0, damping_s >= 0");
  const auto n = static_cast<mesh::Index>(m.points.size());
  auto in_range = [n](mesh::Index i) { return i >= 0 && i < n; };

  const bool fem = body.model == TissueModelKind::corotational_fem;
  ConstraintSet& cs = out.constraints;
  NodeState& s = out.state;
  std::vector<double> tet_volume(m.tets.size());
  for (std::size_t t = 0; t < m.tets.size(); ++t) {
    mesh::Tet tet = m.tets[t];
    for (mesh::Index i : tet) {
      if (!in_range(i)) fail(body, "tetrahedron " + std::to_string(t) + " index out of range");
    }
    double v =
        mesh::signed_volume(m.points[tet[0]], m.points[tet[1]], m.points[tet[2]], m.points[tet[3]]);
    if (!(std::abs(v) > 0)) fail(body, "degenerate tetrahedron " + std::to_string(t));
    if (v < 0) {
      std::swap(tet[2], tet[3]);
      v = -v;
    }
    tet_volume[t] = v;
    for (mesh::Index i : tet) s.mass[offset + i] += mat.density * v / 4;  // lumped mass
    if (fem) {
      const LameParameters l = lame_parameters(mat);
      cs.corotational.push_back(CorotationalTet::make(
          {tet[0] + offset, tet[1] + offset, tet[2] + offset, tet[3] + offset},
          {m.points[tet[0]], m.points[tet[1]], m.points[tet[2]], m.points[tet[3]]}, l.mu, l.lambda,
          mat.damping_s));
      continue;
    }
    const double k = volume_stiffness(mat, v);
    cs.volume.push_back({{tet[0] + offset, tet[1] + offset, tet[2] + offset, tet[3] + offset},
                         v,
                         k,
                         mat.damping_s * k});
  }
  // An FEM body's elasticity is all in its tetrahedra: no edge or area constraints. Its surface
  // is still checked (collision and contact use it).
  for (const Edge& e : fem ? std::vector<Edge>{} : tet_edges(m, tet_volume)) {
    const double len = (m.points[e.b] - m.points[e.a]).norm();
    if (!(len > 0)) fail(body, "zero-length edge");
    const double k = distance_stiffness(mat, e.volume);
    cs.distance.push_back({{e.a + offset, e.b + offset}, len, k, mat.damping_s * k});
  }
  for (const mesh::Triangle& tri : body.surface) {
    for (mesh::Index i : tri) {
      if (!in_range(i)) fail(body, "surface triangle index out of range");
    }
    const double a = AreaConstraint::area(m.points[tri[0]], m.points[tri[1]], m.points[tri[2]]);
    if (!(a > 0)) fail(body, "zero-area surface triangle");
    if (fem) continue;
    const double k = area_stiffness(mat, a);
    cs.area.push_back(
        {{tri[0] + offset, tri[1] + offset, tri[2] + offset}, a, k, mat.damping_s * k});
  }
  for (mesh::Index i : body.fixed_nodes) {
    if (!in_range(i)) fail(body, "fixed node out of range");
    s.fixed[offset + i] = 1;
  }
  for (mesh::Index i = 0; i < n; ++i) {
    if (!s.fixed[offset + i] && !(s.mass[offset + i] > 0)) {
      fail(body, "free node " + std::to_string(i) + " belongs to no tetrahedron");
    }
  }
}

}  // namespace

BuiltModel build_model(std::span<const BodySpec> bodies, std::span<const Binding> bindings) {
  BuiltModel out;
  int total = 0;
  for (const BodySpec& b : bodies) {
    out.offsets.push_back(total);
    total += static_cast<int>(b.mesh.points.size());
  }
  out.offsets.push_back(total);
  out.state.position.reserve(total);
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    out.state.position.insert(out.state.position.end(), bodies[b].mesh.points.begin(),
                              bodies[b].mesh.points.end());
    out.node_body.insert(out.node_body.end(), bodies[b].mesh.points.size(), static_cast<int>(b));
    out.body_damping_s.push_back(bodies[b].material.damping_s);
  }
  out.state.velocity.assign(total, Eigen::Vector3d::Zero());
  out.state.mass.assign(total, 0.0);
  out.state.fixed.assign(total, 0);
  for (std::size_t b = 0; b < bodies.size(); ++b) add_body(bodies[b], out.offsets[b], out);

  for (const Binding& bd : bindings) {
    const int nb = static_cast<int>(bodies.size());
    if (bd.body < 0 || bd.body >= nb || bd.target_body < 0 || bd.target_body >= nb) {
      throw std::invalid_argument("tissue binding: body index out of range");
    }
    const BodySpec& src = bodies[bd.body];
    const BodySpec& dst = bodies[bd.target_body];
    if (bd.node < 0 || bd.node >= static_cast<mesh::Index>(src.mesh.points.size()) ||
        bd.target_tet < 0 || bd.target_tet >= static_cast<mesh::Index>(dst.mesh.tets.size())) {
      throw std::invalid_argument("tissue binding: node or tetrahedron out of range");
    }
    if (!(bd.stiffness >= 0) || !bd.weights.allFinite()) {
      throw std::invalid_argument("tissue binding: need stiffness >= 0 and finite weights");
    }
    const mesh::Tet& t = dst.mesh.tets[bd.target_tet];
    const int o = out.offsets[bd.target_body];
    out.constraints.bindings.push_back({out.offsets[bd.body] + bd.node,
                                        {t[0] + o, t[1] + o, t[2] + o, t[3] + o},
                                        bd.weights,
                                        bd.stiffness,
                                        src.material.damping_s * bd.stiffness});
  }
  spdlog::debug(
      "tissue model: {} bodies, {} nodes, {} edges, {} triangles, {} tets, {} bindings, {} "
      "corotational tets",
      bodies.size(), total, out.constraints.distance.size(), out.constraints.area.size(),
      out.constraints.volume.size(), out.constraints.bindings.size(),
      out.constraints.corotational.size());
  return out;
}

}  // namespace hvss::tissue
