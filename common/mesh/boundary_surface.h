#pragma once
// The boundary of a tet mesh: faces used by exactly one tetrahedron, oriented outward, with the
// topology checks collision relies on (watertight: closed and consistently oriented) and the
// stricter 2-manifold one (no pinched vertex either).

#include "common/mesh/tet_mesh.h"

#include <string>
#include <vector>

namespace hvss::mesh {

struct BoundarySurface {
  // Counter-clockwise seen from outside: (b-a)x(c-a) points away from the owning tet.
  std::vector<Triangle> triangles;
  bool closed = false;    // every edge is shared by exactly two boundary triangles
  bool manifold = false;  // no edge has more than two triangles, no two fans meet at a vertex
  // Closed, consistently oriented and no face in more than two tetrahedra: what a point-in-mesh
  // test (ray parity, winding number) needs. Unlike `manifold` it allows pinched vertices.
  bool watertight = false;
  int pinched_vertices = 0;  // vertices where separate surface sheets meet (pinched_vertices.h)
  int components = 0;        // edge-connected pieces of the surface
  std::string problem;       // what is wrong when !closed or !manifold, else empty
};

// Expects indices in range (a mesh from load_mesh or validate_and_repair). Orientation comes from
// the geometry, so inverted tets still give outward triangles. Linear-time bucketing by vertex;
// 20k tets take about 5 ms in Release.
BoundarySurface extract_boundary(const TetMesh& mesh);

// Points on the boundary, sorted and unique.
std::vector<Index> surface_nodes(const BoundarySurface& surface);

}  // namespace hvss::mesh
