#pragma once
// The repair of pinched vertices where parts of a tetrahedral mesh meet at a single point: the
// vertex's tetrahedra fall into several fans that share no face through it, so the boundary has
// separate sheets there (boundary_surface.h). Meshes made by others have them where two parts
// touch. Each fan after the first gets its own copy of the point, the usual repair of surface
// meshes (one vertex per fan) applied to the tetrahedra: the parts no longer share that node, so
// a part held only by it would come loose (reported). A surface that touches itself around
// tetrahedra that stay face-connected at the vertex is a pinch no split can separate; it is left
// as it is (still watertight). SOFA's raptor has one of the first kind and six of the second.

#include <vector>

#include "common/mesh/tet_mesh.h"

namespace hvss::mesh {

struct PinchRepair {
  std::vector<Index> split;  // the pinched vertices, each kept by its first fan
  int added_points = 0;      // one per further fan, appended to points
  // Pieces joined through shared points, before and after: more after means a part that hung
  // on a split point alone has come loose (face-connected parts never change: two tetrahedra
  // sharing a face through a vertex are in one fan).
  int pieces_before = 0, pieces_after = 0;
};

// Splits every pinched vertex of `mesh` in place; given triangles through a split vertex follow
// the fan whose tetrahedron has that face (or keep the original point if none has).
PinchRepair split_pinched_vertices(TetMesh& mesh);

}  // namespace hvss::mesh
