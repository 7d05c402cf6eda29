#pragma once
// Consistent penetration depth of the tissue into the sphere tool (Heidelberger, Teschner,
// Keiser, Müller, Gross 2004, "Consistent penetration depth estimation for deformable collision
// response"), shared by the penalty contact model and the contact-surface deformation.
// The nearest-face depth of the collision stage flips direction when the closest tissue feature
// changes; this one is continuous. How it is computed is stated above sphere_penetration().

#include "server/deformation/contact_frame.h"

#include <Eigen/Core>

#include <array>
#include <span>
#include <vector>

namespace hvss::deformation {

// A tissue node inside the tool sphere.
struct PenetratingNode {
  int node = 0;                        // model node
  double depth = 0;                    // along `direction` to the tool surface (m), > 0
  Eigen::Vector3d direction{0, 0, 0};  // unit: the way out of the tool (pushes tissue away)
  bool border = false;                 // Sec. 4.2 (has an intersected edge), else propagated
  double heidelberger_depth = 0;       // the paper's border / propagated depth (m), see below
};

// A tissue face overlapping the sphere deeper than its vertices account for.
struct FaceContact {
  std::array<int, 3> nodes{};            // model nodes of the triangle
  Eigen::Vector3d barycentric{0, 0, 0};  // of `point`
  Eigen::Vector3d point{0, 0, 0};        // closest point of the face to the tool centre
  Eigen::Vector3d direction{0, 0, 0};    // unit, from the centre through `point`
  double depth = 0;                      // residual depth (m), > 0
  double face_depth = 0;                 // exact depth R - |point - c| of the face
};

struct SpherePenetration {
  std::vector<PenetratingNode> nodes;
  std::vector<FaceContact> faces;
  int unreached = 0;  // colliding nodes without a surface path to an intersected edge (analytic)
  int sweeps = 0;     // relaxation sweeps run
};

struct PenetrationOptions {
  // false: the paper's breadth-first propagation only (border points never see their colliding
  // neighbours, so the field jumps when a node crosses the tool surface; kept for comparison).
  bool relax = true;
  int max_sweeps = 200;
  double tolerance = 1e-10;  // m: largest change of depth (or R x direction) in a sweep
};

// A triangle of the contacted surfaces that overlaps the sphere: its closest point to the centre
// is nearer than `radius`.
struct OverlappingFace {
  int surface = 0;
  int triangle = 0;
  std::array<int, 3> nodes{};
  Eigen::Vector3d barycentric{0, 0, 0};
  Eigen::Vector3d point{0, 0, 0};
  double distance = 0;  // |point - centre|
};

// The surfaces that have a contact in `frame` (the tool pairs the collision stage allowed),
// sorted, unique.
std::vector<int> contacted_surfaces(const ContactFrame& frame);

// Every triangle of `surfaces` (ids into `table`) that overlaps the sphere (centre, radius) at
// `positions` — recomputed from the positions, not taken from the frame's contacts, because the
// tissue moves between the preprocessing and the later steps. A brute-force scan with a
// bounding-box reject: a few thousand triangles cost some 10 us, less than keeping a second BVH
// in step.
std::vector<OverlappingFace> overlapping_faces(const scene::SurfaceTable& table,
                                               std::span<const int> surfaces,
                                               std::span<const Eigen::Vector3d> positions,
                                               const Eigen::Vector3d& centre, double radius);

// The nearest-face depth flips direction when a node crosses from one face's Voronoi region into
// another's. Heidelberger et al. instead derive depth and direction of every colliding point from
// the *intersected edges*:
//   - border points (Sec. 4.2): for a colliding point x with edges (x, y) that cross the other
//     object's surface at p_i, whose surface normal there is n_i,
//         d(x) = sum_i w_i (p_i - x)·n_i / sum_i w_i,   r(x) = normalize(sum_i w_i n_i),
//         w_i = 1 / |x - p_i|^2;
//   - propagation (Sec. 4.3): the other colliding points, breadth-first over the mesh edges, from
//     their already processed neighbours x_j,
//         d(x) = sum_j m_j ((x_j - x)·r_j + d_j) / sum_j m_j,   r(x) = normalize(sum_j m_j r_j),
//         m_j = 1 / |x - x_j|^2.
// Our tool is a rigid sphere (centre c, radius R), so the intersection of an edge with the tool
// surface and the normal there, (p - c)/R, are analytic.
//
// Depth used: the distance from x along r(x) to the sphere, |x + d r - c| = R (analytic for our
// tool). Heidelberger's propagated depth, (x_j - x)·r_j + d_j, extrapolates the tool surface as the
// plane through x_j with normal r_j; against a small sphere (R = 5 mm, footprint ~3.5 mm) that
// plane lies far outside the curved surface and the propagated depth overestimates the true one by
// up to ~70 % at the deepest node of a 1 mm mesh (measured, tests/unit/methods_contact). The
// directions are the paper's (border normals, propagated by the same weights) — they are what
// makes the response consistent; the depth along them is exact for the sphere and only second-
// order sensitive to the direction, so it is also smoother. heidelberger_depth keeps the paper's
// value for comparison.
//
// Continuity (our addition): in the paper's scheme a border point uses only its intersected
// edges. When its neighbour x enters the tool, the edge to x stops being intersected and its term
// vanishes at once although x is still on the tool surface — the direction of the border point
// jumps (measured: 5 % force jumps within 1 um of sideways motion at 1.5 mm depth on a 4 mm mesh).
// We therefore relax the two formulas together: every colliding point averages, with the paper's
// weights, the estimates of its intersected edges and of its colliding neighbours, swept until
// the field is stationary. At the instant x enters it is on the surface, so its own estimate is
// (depth 0, normal there) and the term it now contributes to its neighbour equals the one its
// edge contributed before: the field, and the force, are continuous.
//
// Topology: the ContactFrame carries the tissue surfaces, not the tetrahedra, so the graph is the
// surface mesh (nodes and edges of the surface triangles that overlap the sphere). This covers
// every node that can enter a sphere pressing from outside; an interior node reached only after
// the surface layer has been pushed through has no surface path and gets no depth here (the
// contact-surface method projects it analytically, see contact_surface.h).
//
// Coarse sampling: a sphere can overlap a large face while none of its vertices is inside. Each
// overlapping face therefore also yields a face contact at its closest point to the centre with the
// part of the exact depth R - |q - c| that its vertices do not already carry (barycentric
// interpolation of their consistent depths). The residual is continuous: it equals the full face
// depth while no vertex is inside, and a vertex entering the sphere starts with depth 0 — so the
// force does not jump when the first vertex enters (a plain "faces only when no vertex is inside"
// switch would drop the whole face force at that instant).
//
// Heidelberger et al.'s depth and direction of every tissue node inside the tool sphere (frame's
// tool_centre, tool_radius) and the coarse-sampling face contacts, at `positions` (the model's
// global node positions). Empty when the frame has no contacts.
SpherePenetration sphere_penetration(const ContactFrame& frame,
                                     std::span<const Eigen::Vector3d> positions,
                                     const PenetrationOptions& options = {});

}  // namespace hvss::deformation
