#include "server/collision/triangle_geometry.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace hvss::collision::geometry {

namespace {

// Closest point on segment [a, b] to p, with the parameter along it.
ClosestPoint closest_on_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                const Eigen::Vector3d& b, int ia, int ib) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  ClosestPoint out{a + t * ab, Eigen::Vector3d::Zero()};
  out.barycentric[ia] += 1.0 - t;
  out.barycentric[ib] += t;
  return out;
}

// Zero-area triangle: Ericson's divisions would be 0/0, so take the best of the three edges.
ClosestPoint closest_on_degenerate(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                   const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const std::array<ClosestPoint, 3> candidates = {closest_on_segment(p, a, b, 0, 1),
                                                  closest_on_segment(p, b, c, 1, 2),
                                                  closest_on_segment(p, c, a, 2, 0)};
  const auto* best = &candidates[0];
  for (const auto& cand : candidates) {
    if ((cand.point - p).squaredNorm() < (best->point - p).squaredNorm()) best = &cand;
  }
  return *best;
}

}  // namespace

ClosestPoint closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                       const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a;
  const Eigen::Vector3d ac = c - a;
  const double scale2 = std::max({ab.squaredNorm(), ac.squaredNorm(), (c - b).squaredNorm()});
  if (ab.cross(ac).squaredNorm() <= 1e-24 * scale2 * scale2) {
    return closest_on_degenerate(p, a, b, c);
  }
  // Ericson 5.1.5: classify p against the Voronoi regions of vertices, edges, face in turn.
  const Eigen::Vector3d ap = p - a;
  const double d1 = ab.dot(ap);
  const double d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return {a, {1.0, 0.0, 0.0}};

  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp);
  const double d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return {b, {0.0, 1.0, 0.0}};

  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    const double v = d1 / (d1 - d3);
    return {a + v * ab, {1.0 - v, v, 0.0}};
  }

  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp);
  const double d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return {c, {0.0, 0.0, 1.0}};

  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    const double w = d2 / (d2 - d6);
    return {a + w * ac, {1.0 - w, 0.0, w}};
  }

  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {b + w * (c - b), {0.0, 1.0 - w, w}};
  }

  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom;
  const double w = vc * denom;
  return {a + ab * v + ac * w, {1.0 - v - w, v, w}};
}

RayHit ray_triangle(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& a,
                    const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  // Tolerances: barycentric ones are relative (dimensionless); distances scale with the triangle.
  constexpr double kBaryTol = 1e-9;
  const Eigen::Vector3d e1 = b - a;
  const Eigen::Vector3d e2 = c - a;
  const double scale = std::max(e1.norm(), e2.norm());
  RayHit out;
  if (scale == 0.0) return out;

  const Eigen::Vector3d pvec = d.cross(e2);
  const double det = e1.dot(pvec);
  const Eigen::Vector3d tvec = o - a;
  if (std::abs(det) <= 1e-12 * e1.norm() * e2.norm() * d.norm()) {
    // Ray parallel to the plane: it cannot cross the triangle, but if it runs inside the plane the
    // parity count around here is ambiguous.
    const Eigen::Vector3d n = e1.cross(e2);
    const double n_norm = n.norm();
    out.degenerate = n_norm == 0.0 || std::abs(tvec.dot(n)) <= 1e-9 * scale * n_norm;
    return out;
  }
  const double inv = 1.0 / det;
  const double u = tvec.dot(pvec) * inv;
  if (u < -kBaryTol || u > 1.0 + kBaryTol) return out;
  const Eigen::Vector3d qvec = tvec.cross(e1);
  const double v = d.dot(qvec) * inv;
  if (v < -kBaryTol || u + v > 1.0 + kBaryTol) return out;
  const double t = e2.dot(qvec) * inv;
  const double t_tol = 1e-12 * scale / d.norm();
  if (t < -t_tol) return out;
  out.t = t;
  out.hit = true;
  // On the triangle itself, or through an edge / vertex shared with a neighbour: counted once or
  // twice depending on rounding, so the caller must not trust this ray.
  out.degenerate = std::abs(t) <= t_tol || u < kBaryTol || v < kBaryTol || u + v > 1.0 - kBaryTol;
  return out;
}

double solid_angle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                   const Eigen::Vector3d& c) {
  const Eigen::Vector3d va = a - p;
  const Eigen::Vector3d vb = b - p;
  const Eigen::Vector3d vc = c - p;
  const double la = va.norm();
  const double lb = vb.norm();
  const double lc = vc.norm();
  const double num = va.dot(vb.cross(vc));
  const double den = la * lb * lc + va.dot(vb) * lc + va.dot(vc) * lb + vb.dot(vc) * la;
  return 2.0 * std::atan2(num, den);
}

std::optional<double> sphere_triangle_toi(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                                          double r, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const double r2 = r * r;
  const Eigen::Vector3d d = to - from;
  const Eigen::Vector3d off = from - closest_point_on_triangle(from, a, b, c).point;
  const double off2 = off.squaredNorm();
  if (off2 < r2) return 0.0;
  // Touching (to rounding) at the start: a contact now only if moving closer. A tool left exactly
  // at its first-contact position by backtracking must be free to move away.
  if (off2 <= r2 * (1.0 + 1e-9) && d.dot(off) < -1e-9 * d.norm() * std::sqrt(off2)) return 0.0;
  const double dd = d.squaredNorm();
  if (dd == 0.0) return std::nullopt;

  // A double root of a cylinder/sphere entry is a tangent graze: distance reaches r and grows
  // again without any overlap (e.g. sliding exactly at contact distance over a flat triangulated
  // face). Rejecting near-double roots loses only overlaps < ~1e-10 of the radius.
  constexpr double kGraze = 1e-10;
  double best = std::numeric_limits<double>::infinity();
  const auto consider = [&](double t) {
    if (t >= 0.0 && t <= 1.0 && t < best) best = t;
  };

  // Face caps: the planes at distance r on either side, restricted to the triangle's prism.
  const Eigen::Vector3d n_raw = (b - a).cross(c - a);
  const double n_norm = n_raw.norm();
  if (n_norm > 0.0) {
    const Eigen::Vector3d n = n_raw / n_norm;
    const double s0 = (from - a).dot(n);
    const double dn = d.dot(n);
    if (std::abs(s0) > r && s0 * dn < 0.0) {
      const double t = (std::abs(s0) - r) / std::abs(dn);
      if (t <= 1.0) {
        const Eigen::Vector3d q = from + t * d - std::copysign(r, s0) * n;  // on the plane
        // Inside test by signed sub-areas (boundary belongs to the edge cylinders anyway).
        const bool inside = (b - a).cross(q - a).dot(n) >= 0.0 &&
                            (c - b).cross(q - b).dot(n) >= 0.0 &&
                            (a - c).cross(q - c).dot(n) >= 0.0;
        if (inside) consider(t);
      }
    }
  }

  // Edge cylinders of radius r, restricted to the segment's extent. A centre already within the
  // infinite cylinder (C <= 0) or moving along its axis (A ~ 0) can only enter the finite cylinder
  // through an end, which the vertex spheres below cover.
  const std::array<std::array<const Eigen::Vector3d*, 2>, 3> edges = {
      {{&a, &b}, {&b, &c}, {&c, &a}}};
  for (const auto& edge : edges) {
    const Eigen::Vector3d& p = *edge[0];
    const Eigen::Vector3d e = *edge[1] - p;
    const double ee = e.squaredNorm();
    if (ee == 0.0) continue;
    const Eigen::Vector3d m = from - p;
    const Eigen::Vector3d m_perp = m - (m.dot(e) / ee) * e;
    const Eigen::Vector3d d_perp = d - (d.dot(e) / ee) * e;
    const double qa = d_perp.squaredNorm();
    const double qb = 2.0 * m_perp.dot(d_perp);
    const double qc = m_perp.squaredNorm() - r2;
    if (qc <= 0.0 || qa <= 1e-30 * dd) continue;
    const double disc = qb * qb - 4.0 * qa * qc;
    if (disc <= kGraze * qb * qb) continue;  // misses, or a tangent graze (double root)
    const double t = (-qb - std::sqrt(disc)) / (2.0 * qa);
    const double s = (m + t * d).dot(e) / ee;
    if (s >= 0.0 && s <= 1.0) consider(t);
  }

  // Vertex spheres of radius r (the start is outside all of them: checked above).
  for (const Eigen::Vector3d* v : {&a, &b, &c}) {
    const Eigen::Vector3d m = from - *v;
    const double qb = 2.0 * m.dot(d);
    const double qc = m.squaredNorm() - r2;
    const double disc = qb * qb - 4.0 * dd * qc;
    if (disc <= kGraze * qb * qb) continue;
    consider((-qb - std::sqrt(disc)) / (2.0 * dd));
  }

  if (best > 1.0) return std::nullopt;
  return best;
}

}  // namespace hvss::collision::geometry
