#pragma once
// A tetrahedral mesh as loaded from a file: the value type every stage shares.
// Units are SI (metres) once a scene has applied its scale.

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross() in signed_volume

#include <array>
#include <cstdint>
#include <vector>

namespace hvss::mesh {

using Index = std::int32_t;
using Tet = std::array<Index, 4>;
using Triangle = std::array<Index, 3>;

struct TetMesh {
  std::vector<Eigen::Vector3d> points;
  std::vector<Tet> tets;
  // Surface triangles the file itself gave (may be empty). Boundary extraction does not need them.
  std::vector<Triangle> given_triangles;
};

// Signed volume of tetrahedron (a, b, c, d): positive when (b-a, c-a, d-a) is right-handed.
inline double signed_volume(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                            const Eigen::Vector3d& c, const Eigen::Vector3d& d) {
  return (b - a).cross(c - a).dot(d - a) / 6.0;
}

}  // namespace hvss::mesh
