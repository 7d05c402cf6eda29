#pragma once
// Exact per-triangle geometry the collision stage computes itself instead of trusting FCL's
// contact data (docs/ARCHITECTURE.md: FCL 0.7's sphere-mesh depth is negative, its normal
// points mesh -> sphere, and num_max_contacts = 1 returns the first triangle, not the deepest).
// FCL-free, header cheap.

#include <Eigen/Core>

#include <optional>

namespace hvss::collision::geometry {

struct ClosestPoint {
  Eigen::Vector3d point;        // closest point on the triangle
  Eigen::Vector3d barycentric;  // weights of (a, b, c), sum to 1
};

// Closest point on triangle (a, b, c) to p: Ericson, "Real-Time Collision Detection", 5.1.5
// (Voronoi-region classification, no square roots). Degenerate triangles are handled: the answer
// then lies on one of the edges.
ClosestPoint closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                       const Eigen::Vector3d& b, const Eigen::Vector3d& c);

// Ray o + t*d (t > 0) against triangle (a, b, c), Moeller-Trumbore. `degenerate` is set when the
// answer is numerically ambiguous: the ray grazes an edge or vertex, runs (nearly) in the
// triangle's plane, or starts on the triangle. Parity counting must then retry another direction.
struct RayHit {
  bool hit = false;
  bool degenerate = false;
  double t = 0.0;
};
RayHit ray_triangle(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& a,
                    const Eigen::Vector3d& b, const Eigen::Vector3d& c);

// Signed solid angle of triangle (a, b, c) seen from p (Van Oosterom & Strackee 1983), in
// [-2pi, 2pi]; positive when p lies behind the triangle's right-handed normal (b-a)x(c-a). Summed
// over a closed outward surface / 4pi it is the generalized winding number (Jacobson et al. 2013):
// 1 inside, 0 outside.
double solid_angle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                   const Eigen::Vector3d& c);

// First time t in [0, 1] at which a sphere of radius r whose centre moves from `from` to `to`
// touches triangle (a, b, c) (distance centre-triangle == r), or nullopt. Returns 0 when it
// already overlaps at `from`, or touches there and moves closer (touching and moving away or
// sliding is not a contact, nor is a tangent graze that never overlaps). Exact: the Minkowski sum
// triangle + ball is bounded by two face caps, three edge cylinders and three vertex spheres; the
// first entry into the sum is the earliest valid entry into one of those pieces (Ericson 5.5.7 in
// spirit, solved in closed form).
std::optional<double> sphere_triangle_toi(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                                          double r, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c);

}  // namespace hvss::collision::geometry
