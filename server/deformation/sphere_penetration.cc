#include "server/deformation/sphere_penetration.h"

#include "server/collision/triangle_geometry.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <utility>

namespace hvss::deformation {

namespace {

// Weights 1/|x - p|^2 of Heidelberger et al. (Sec. 4.2, 4.3) are unbounded as x reaches p; the
// floor only keeps them finite (a point 1 nm from the tool surface already dominates its sum).
constexpr double kMinSquaredDistance = 1e-18;  // (1 nm)^2

// Parameter t in (0, 1] where the segment a -> b (a inside the sphere, b outside) leaves it:
// the larger root of |a + t (b - a) - c|^2 = R^2 (its constant term is negative, so one root is
// negative and this one is in (0, 1]).
Eigen::Vector3d exit_point(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                           const Eigen::Vector3d& c, double radius) {
  const Eigen::Vector3d d = b - a, f = a - c;
  const double qa = d.squaredNorm(), qb = 2 * d.dot(f), qc = f.squaredNorm() - radius * radius;
  if (qa == 0) return a;
  const double t = (-qb + std::sqrt(std::max(0.0, qb * qb - 4 * qa * qc))) / (2 * qa);
  return a + std::clamp(t, 0.0, 1.0) * d;
}

// Distance from x (inside the sphere) along the unit direction r to the sphere: the positive root
// of |x + t r - c| = R, which exists for every direction when |x - c| < R.
double depth_along(const Eigen::Vector3d& x, const Eigen::Vector3d& r, const Eigen::Vector3d& c,
                   double radius) {
  const Eigen::Vector3d f = x - c;
  const double b = f.dot(r);
  return -b + std::sqrt(std::max(0.0, b * b - f.squaredNorm() + radius * radius));
}

Eigen::Vector3d radial(const Eigen::Vector3d& x, const Eigen::Vector3d& c,
                       const Eigen::Vector3d& fallback) {
  const Eigen::Vector3d v = x - c;
  const double n = v.norm();
  return n > 1e-12 ? Eigen::Vector3d(v / n) : fallback;
}

}  // namespace

std::vector<int> contacted_surfaces(const ContactFrame& frame) {
  std::vector<int> out;
  for (const auto& c : frame.contacts) out.push_back(c.surface);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::vector<OverlappingFace> overlapping_faces(const scene::SurfaceTable& table,
                                               std::span<const int> surfaces,
                                               std::span<const Eigen::Vector3d> positions,
                                               const Eigen::Vector3d& centre, double radius) {
  std::vector<OverlappingFace> out;
  const Eigen::Array3d lo = centre.array() - radius, hi = centre.array() + radius;
  for (int s : surfaces) {
    const auto& triangles = table[s].triangles;
    for (int t = 0; t < static_cast<int>(triangles.size()); ++t) {
      const auto& tri = triangles[t];
      const Eigen::Vector3d& a = positions[tri[0]];
      const Eigen::Vector3d& b = positions[tri[1]];
      const Eigen::Vector3d& c = positions[tri[2]];
      const Eigen::Array3d tmin = a.array().min(b.array()).min(c.array());
      const Eigen::Array3d tmax = a.array().max(b.array()).max(c.array());
      if ((tmin > hi).any() || (tmax < lo).any()) continue;
      const auto cp = collision::geometry::closest_point_on_triangle(centre, a, b, c);
      const double distance = (cp.point - centre).norm();
      if (distance >= radius) continue;
      out.push_back({s, t, {tri[0], tri[1], tri[2]}, cp.barycentric, cp.point, distance});
    }
  }
  return out;
}

SpherePenetration sphere_penetration(const ContactFrame& frame,
                                     std::span<const Eigen::Vector3d> positions,
                                     const PenetrationOptions& options) {
  SpherePenetration out;
  if (!frame.in_contact() || frame.surfaces == nullptr) return out;
  const Eigen::Vector3d& c = frame.tool_centre;
  const double radius = frame.tool_radius;
  // Where to push when a point sits at the centre: away from the tool as the collision stage saw
  // it (contact normals point from the tissue towards the tool).
  const Eigen::Vector3d fallback = -frame.contacts.front().normal;

  const auto faces =
      overlapping_faces(*frame.surfaces, contacted_surfaces(frame), positions, c, radius);

  // The colliding region's graph: nodes and edges of the overlapping faces. Every surface node
  // inside the sphere has all its incident faces overlapping, so all its surface edges — and all
  // intersected edges — are here.
  std::vector<int> nodes;
  for (const auto& f : faces) nodes.insert(nodes.end(), f.nodes.begin(), f.nodes.end());
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
  const auto local = [&](int node) {
    return static_cast<int>(std::lower_bound(nodes.begin(), nodes.end(), node) - nodes.begin());
  };
  std::vector<std::pair<int, int>> edges;
  for (const auto& f : faces) {
    for (int k = 0; k < 3; ++k) {
      const int a = local(f.nodes[k]), b = local(f.nodes[(k + 1) % 3]);
      edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  const int n = static_cast<int>(nodes.size());
  std::vector<int> start(n + 1, 0), adjacent(2 * edges.size());
  for (const auto& [a, b] : edges) {
    ++start[a + 1];
    ++start[b + 1];
  }
  for (int i = 0; i < n; ++i) start[i + 1] += start[i];
  {
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (const auto& [a, b] : edges) {
      adjacent[fill[a]++] = b;
      adjacent[fill[b]++] = a;
    }
  }
  const auto x = [&](int i) -> const Eigen::Vector3d& { return positions[nodes[i]]; };

  std::vector<char> inside(n, 0), known(n, 0);
  std::vector<double> depth(n, 0);
  // Per colliding point, its intersected edges' sums of Sec. 4.2 (w, w d, w n), for the relaxation.
  std::vector<double> border_w(n, 0), border_wd(n, 0);
  std::vector<Eigen::Vector3d> border_wn(n, Eigen::Vector3d::Zero());
  std::vector<Eigen::Vector3d> direction(n, Eigen::Vector3d::Zero());
  for (int i = 0; i < n; ++i) inside[i] = (x(i) - c).squaredNorm() < radius * radius;

  // Border points (Sec. 4.2): from the intersected edges, i.e. edges from a colliding point to a
  // point outside; p is where the edge crosses the sphere and n = (p - c)/R its normal there.
  std::vector<int> layer;
  for (int i = 0; i < n; ++i) {
    if (!inside[i]) continue;
    double w_sum = 0, wd_sum = 0;
    Eigen::Vector3d wn_sum = Eigen::Vector3d::Zero();
    for (int e = start[i]; e < start[i + 1]; ++e) {
      const int j = adjacent[e];
      if (inside[j]) continue;
      const Eigen::Vector3d p = exit_point(x(i), x(j), c, radius);
      const Eigen::Vector3d normal = (p - c) / radius;
      const double w = 1.0 / std::max((x(i) - p).squaredNorm(), kMinSquaredDistance);
      w_sum += w;
      wd_sum += w * (p - x(i)).dot(normal);
      wn_sum += w * normal;
    }
    border_w[i] = w_sum;
    border_wd[i] = wd_sum;
    border_wn[i] = wn_sum;
    if (w_sum == 0) continue;
    depth[i] = wd_sum / w_sum;  // > 0: (p - x)·n = R - (x - c)·n > R - |x - c| > 0
    direction[i] = wn_sum.norm() > 1e-12 * w_sum ? Eigen::Vector3d(wn_sum.normalized())
                                                 : radial(x(i), c, fallback);
    known[i] = 1;
    layer.push_back(i);
  }
  const std::vector<int> border = layer;

  // Propagation (Sec. 4.3), breadth-first: each layer is computed only from the layers before it,
  // so the result does not depend on the order nodes are visited within a layer.
  std::vector<int> next;
  std::vector<std::pair<double, Eigen::Vector3d>> values;
  while (!layer.empty()) {
    next.clear();
    for (int i : layer) {
      for (int e = start[i]; e < start[i + 1]; ++e) {
        const int j = adjacent[e];
        if (inside[j] && !known[j]) next.push_back(j);
      }
    }
    std::sort(next.begin(), next.end());
    next.erase(std::unique(next.begin(), next.end()), next.end());
    values.clear();
    for (int i : next) {
      double m_sum = 0, md_sum = 0;
      Eigen::Vector3d mr_sum = Eigen::Vector3d::Zero();
      for (int e = start[i]; e < start[i + 1]; ++e) {
        const int j = adjacent[e];
        if (!known[j]) continue;
        const double m = 1.0 / std::max((x(i) - x(j)).squaredNorm(), kMinSquaredDistance);
        m_sum += m;
        md_sum += m * ((x(j) - x(i)).dot(direction[j]) + depth[j]);
        mr_sum += m * direction[j];
      }
      const Eigen::Vector3d r = mr_sum.norm() > 1e-12 * m_sum ? Eigen::Vector3d(mr_sum.normalized())
                                                              : radial(x(i), c, fallback);
      values.emplace_back(std::max(0.0, md_sum / m_sum), r);
    }
    for (std::size_t k = 0; k < next.size(); ++k) {
      depth[next[k]] = values[k].first;
      direction[next[k]] = values[k].second;
      known[next[k]] = 1;
    }
    std::swap(layer, next);
  }

  std::vector<double> paper_depth = depth;

  // Relaxation (see the header): every colliding point combines its intersected edges (Sec. 4.2)
  // and its colliding neighbours (Sec. 4.3) with the same weights, swept Gauss-Seidel in the
  // breadth-first order until nothing changes. The breadth-first result is the first sweep's
  // starting point; the fixed point does not depend on which points count as "border", so a
  // node crossing the tool surface changes the field continuously.
  if (options.relax) {
    std::vector<int> order;
    for (int i : border) order.push_back(i);
    for (int i = 0; i < n; ++i) {
      if (inside[i] && known[i] && !std::binary_search(border.begin(), border.end(), i)) {
        order.push_back(i);
      }
    }
    for (int sweep = 0; sweep < options.max_sweeps; ++sweep) {
      double change = 0;
      for (int i : order) {
        double m_sum = border_w[i], md_sum = border_wd[i];
        Eigen::Vector3d mr_sum = border_wn[i];
        for (int e = start[i]; e < start[i + 1]; ++e) {
          const int j = adjacent[e];
          if (!inside[j] || !known[j]) continue;
          const double m = 1.0 / std::max((x(i) - x(j)).squaredNorm(), kMinSquaredDistance);
          m_sum += m;
          md_sum += m * ((x(j) - x(i)).dot(direction[j]) + depth[j]);
          mr_sum += m * direction[j];
        }
        if (mr_sum.norm() <= 1e-12 * m_sum) continue;
        const double d = std::max(0.0, md_sum / m_sum);
        const Eigen::Vector3d r = mr_sum.normalized();
        change = std::max(change, std::abs(d - depth[i]) + radius * (r - direction[i]).norm());
        depth[i] = d;
        direction[i] = r;
      }
      out.sweeps = sweep + 1;
      if (change < options.tolerance) break;
    }
  }

  const auto is_border = [&](int i) { return std::binary_search(border.begin(), border.end(), i); };
  std::vector<double> depth_along_direction(n, 0);
  for (int i = 0; i < n; ++i) {
    if (!inside[i]) continue;
    if (!known[i]) {
      // A component entirely inside the tool (no intersected edge reaches it): the sphere's own
      // depth, which is what the propagation converges to on a fine mesh.
      depth[i] = radius - (x(i) - c).norm();
      direction[i] = radial(x(i), c, fallback);
      paper_depth[i] = depth[i];
      ++out.unreached;
    }
    // The depth used is the distance to the tool surface along the consistent direction (see
    // the header); Heidelberger's propagated value is kept for comparison.
    const double along = depth_along(x(i), direction[i], c, radius);
    depth_along_direction[i] = along;
    if (along > 0) {
      out.nodes.push_back({nodes[i], along, direction[i], is_border(i), paper_depth[i]});
    }
  }

  // Coarse-sampling face contacts: the part of each overlapping face's exact depth that the
  // interpolated vertex depths do not carry (continuous in the geometry, see the header).
  for (const auto& f : faces) {
    double carried = 0;
    for (int k = 0; k < 3; ++k) {
      const int i = local(f.nodes[k]);
      if (inside[i]) carried += f.barycentric[k] * depth_along_direction[i];
    }
    const double face_depth = radius - f.distance;
    const double residual = face_depth - carried;
    if (residual <= 0) continue;
    Eigen::Vector3d dir;
    if (f.distance > 1e-12) {
      dir = (f.point - c) / f.distance;
    } else {
      // Centre on the face: push the face to the side away from the tool, i.e. against its
      // outward normal (the tool approaches from outside).
      const Eigen::Vector3d& a = positions[f.nodes[0]];
      const Eigen::Vector3d normal = (positions[f.nodes[1]] - a).cross(positions[f.nodes[2]] - a);
      dir = normal.norm() > 0 ? Eigen::Vector3d(-normal.normalized()) : fallback;
    }
    out.faces.push_back({f.nodes, f.barycentric, f.point, dir, residual, face_depth});
  }
  return out;
}

}  // namespace hvss::deformation
