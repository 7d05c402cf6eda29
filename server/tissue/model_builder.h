#pragma once
// Turns bodies (meshes + materials) and bindings into global constraints and mass points:
// bodies are concatenated in the global node numbering; edges are extracted from the tetrahedra.

#include <span>
#include <vector>

#include "server/tissue/body_spec.h"
#include "server/tissue/constraint_set.h"
#include "server/tissue/node_state.h"

namespace hvss::tissue {

struct BuiltModel {
  ConstraintSet constraints;
  NodeState state;                     // at rest
  std::vector<int> offsets;            // first global node of each body, plus the total
  std::vector<int> node_body;          // body of each global node
  std::vector<double> body_damping_s;  // per body
};

// Throws std::invalid_argument on out-of-range indices, degenerate (zero-volume) tetrahedra,
// zero-length edges, zero-area surface triangles, or a free node that belongs to no tetrahedron.
BuiltModel build_model(std::span<const BodySpec> bodies, std::span<const Binding> bindings);

}  // namespace hvss::tissue
