#include "common/mesh/mesh_writer.h"

#include "common/mesh/mesh_error.h"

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
  const std::string text = format_msh41(mesh);
  std::ofstream os(file, std::ios::binary);
  os.write(text.data(), static_cast<std::streamsize>(text.size()));
  os.close();
  if (!os) throw MeshError(file.string() + ": cannot write file");
}

}  // namespace hvss::mesh
