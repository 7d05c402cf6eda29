#include "common/mesh/mesh_writer.h"

#include "common/mesh/mesh_error.h"
#include "common/mesh/vtk_cell_types.h"

#include <charconv>
#include <fstream>

namespace hvss::mesh {
namespace {

void append(std::string& out, double v) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, end);
}

void append(std::string& out, long long v) {
  char buf[24];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, end);
}

void write_text(const std::string& text, const std::filesystem::path& file) {
  std::ofstream os(file, std::ios::binary);
  os.write(text.data(), static_cast<std::streamsize>(text.size()));
  os.close();
  if (!os) throw MeshError(file.string() + ": cannot write file");
}

template <class Cell>
void check_cells(std::span<const Cell> cells, long long points, const char* what) {
  for (const Cell& c : cells) {
    for (const Index i : c) {
      if (i < 0 || i >= points) {
        throw MeshError(std::string("format_vtu: a ") + what + " names point " + std::to_string(i) +
                        " of " + std::to_string(points));
      }
    }
  }
}

void append_values(std::string& out, std::span<const double> values) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    out += (i % 3 == 0) ? "\n" : " ";
    append(out, values[i]);
  }
  out += '\n';
}

}  // namespace

std::string format_msh41(const TetMesh& mesh) {
  std::string out;
  out.reserve(64 * (mesh.points.size() + mesh.tets.size()));
  const bool has_triangles = !mesh.given_triangles.empty();
  const long long n = static_cast<long long>(mesh.points.size());
  Eigen::Vector3d lo = Eigen::Vector3d::Zero();
  Eigen::Vector3d hi = Eigen::Vector3d::Zero();
  if (!mesh.points.empty()) {
    lo = hi = mesh.points.front();
    for (const auto& p : mesh.points) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  auto bbox = [&] {
    for (int k = 0; k < 3; ++k) {
      out += ' ';
      append(out, lo[k]);
    }
    for (int k = 0; k < 3; ++k) {
      out += ' ';
      append(out, hi[k]);
    }
  };
  out += "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Entities\n0 0 ";
  out += has_triangles ? "1 1\n" : "0 1\n";
  if (has_triangles) {
    out += "1";
    bbox();
    out += " 0 0\n";
  }
  out += "1";
  bbox();
  out += has_triangles ? " 0 1 1\n" : " 0 0\n";
  out += "$EndEntities\n$Nodes\n1 ";
  append(out, n);
  out += " 1 ";
  append(out, n);
  out += "\n3 1 0 ";
  append(out, n);
  out += '\n';
  for (long long i = 1; i <= n; ++i) {
    append(out, i);
    out += '\n';
  }
  for (const auto& p : mesh.points) {
    append(out, p.x());
    out += ' ';
    append(out, p.y());
    out += ' ';
    append(out, p.z());
    out += '\n';
  }
  const long long tets = static_cast<long long>(mesh.tets.size());
  const long long tris = static_cast<long long>(mesh.given_triangles.size());
  out += "$EndNodes\n$Elements\n";
  append(out, has_triangles ? 2LL : 1LL);
  out += ' ';
  append(out, tets + tris);
  out += " 1 ";
  append(out, tets + tris);
  out += '\n';
  long long tag = 1;
  if (has_triangles) {
    out += "2 1 2 ";
    append(out, tris);
    out += '\n';
    for (const Triangle& t : mesh.given_triangles) {
      append(out, tag++);
      for (const Index i : t) {
        out += ' ';
        append(out, static_cast<long long>(i) + 1);
      }
      out += '\n';
    }
  }
  out += "3 1 4 ";
  append(out, tets);
  out += '\n';
  for (const Tet& t : mesh.tets) {
    append(out, tag++);
    for (const Index i : t) {
      out += ' ';
      append(out, static_cast<long long>(i) + 1);
    }
    out += '\n';
  }
  out += "$EndElements\n";
  return out;
}

void write_msh41(const TetMesh& mesh, const std::filesystem::path& file) {
  write_text(format_msh41(mesh), file);
}

std::string format_vtu(const VtuPiece& piece) {
  if (piece.positions.size() % 3 != 0) {
    throw MeshError("format_vtu: " + std::to_string(piece.positions.size()) +
                    " coordinates is not 3 per point");
  }
  const long long n = static_cast<long long>(piece.positions.size() / 3);
  if (!piece.displacement.empty() && piece.displacement.size() != piece.positions.size()) {
    throw MeshError("format_vtu: displacement has " + std::to_string(piece.displacement.size()) +
                    " values for " + std::to_string(n) + " points");
  }
  check_cells(piece.tets, n, "tetrahedron");
  check_cells(piece.triangles, n, "triangle");
  const long long cells = static_cast<long long>(piece.tets.size() + piece.triangles.size());

  std::string out;
  out.reserve(static_cast<std::size_t>(64 * n + 32 * cells));
  out +=
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
      "header_type=\"UInt64\">\n<UnstructuredGrid>\n<Piece NumberOfPoints=\"";
  append(out, n);
  out += "\" NumberOfCells=\"";
  append(out, cells);
  out += "\">\n";
  if (!piece.displacement.empty()) {
    out += "<PointData Vectors=\"displacement\">\n";
    out +=
        "<DataArray type=\"Float64\" Name=\"displacement\" NumberOfComponents=\"3\" "
        "format=\"ascii\">";
    append_values(out, piece.displacement);
    out += "</DataArray>\n</PointData>\n";
  }
  out +=
      "<Points>\n<DataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\" "
      "format=\"ascii\">";
  append_values(out, piece.positions);
  out += "</DataArray>\n</Points>\n<Cells>\n";
  out += "<DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">\n";
  auto cell_line = [&](const auto& c) {
    for (std::size_t k = 0; k < c.size(); ++k) {
      if (k) out += ' ';
      append(out, static_cast<long long>(c[k]));
    }
    out += '\n';
  };
  for (const Tet& t : piece.tets) cell_line(t);
  for (const Triangle& t : piece.triangles) cell_line(t);
  out += "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  long long offset = 0;
  for (std::size_t i = 0; i < piece.tets.size(); ++i) {
    append(out, offset += 4);
    out += '\n';
  }
  for (std::size_t i = 0; i < piece.triangles.size(); ++i) {
    append(out, offset += 3);
    out += '\n';
  }
  out += "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  const std::string tet_type = std::to_string(detail::kVtkTetra) + "\n";
  const std::string triangle_type = std::to_string(detail::kVtkTriangle) + "\n";
  for (std::size_t i = 0; i < piece.tets.size(); ++i) out += tet_type;
  for (std::size_t i = 0; i < piece.triangles.size(); ++i) out += triangle_type;
  out += "</DataArray>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  return out;
}

void write_vtu(const VtuPiece& piece, const std::filesystem::path& file) {
  write_text(format_vtu(piece), file);
}

}  // namespace hvss::mesh
