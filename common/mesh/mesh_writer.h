#pragma once
// Mesh writers: Gmsh 4.1 ASCII (so tests can round-trip the 4.1 reader and tools can export) and
// VTK XML UnstructuredGrid (.vtu, ASCII), the frames of hvss-observe's ParaView time series.
// Coordinates use the shortest text that reads back bit-exact.

#include "common/mesh/tet_mesh.h"

#include <filesystem>
#include <span>
#include <string>

namespace hvss::mesh {

// One volume entity holding all nodes (tags 1..n) and tets; given triangles go in a surface
// entity. Coordinates use the shortest text that reads back bit-exact.
std::string format_msh41(const TetMesh& mesh);

// Writes format_msh41(mesh) to file. Throws MeshError when the file cannot be written.
void write_msh41(const TetMesh& mesh, const std::filesystem::path& file);

// One .vtu piece: points (x0 y0 z0 x1 ..., the wire's flat layout) and the cells to write,
// tetrahedra (VTK type 10) then triangles (VTK type 5); either list may be empty. With
// `displacement` (3 per point, or empty) a point-data vector of that name is written too, for
// ParaView's colouring and warp-by-vector.
struct VtuPiece {
  std::span<const double> positions;
  std::span<const Tet> tets;
  std::span<const Triangle> triangles;
  std::span<const double> displacement;
};

// Throws MeshError if positions or displacement are not 3 per point, or a cell names a point
// that does not exist. read_vtu() reads the result back exactly.
std::string format_vtu(const VtuPiece& piece);

// Writes format_vtu(piece) to file. Throws MeshError when the file cannot be written.
void write_vtu(const VtuPiece& piece, const std::filesystem::path& file);

}  // namespace hvss::mesh
