#include "bench/hvss_bench/peer_body.h"

#include "server/collision/triangle_geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <unordered_set>

namespace hvss::bench {

std::vector<double> lumped_masses(const PeerBody& body) {
  std::vector<double> m(body.points.size(), 0.0);
  for (const auto& t : body.tets) {
    const auto& p = body.points;
    const double v = std::abs(mesh::signed_volume(p[t[0]], p[t[1]], p[t[2]], p[t[3]]));
    for (const auto i : t) m[static_cast<std::size_t>(i)] += 0.25 * body.material.density * v;
  }
  return m;
}

std::vector<std::array<int, 2>> unique_edges(std::span<const mesh::Tet> tets) {
  std::vector<std::array<int, 2>> out;
  std::unordered_set<std::uint64_t> seen;
  seen.reserve(tets.size() * 7);
  for (const auto& t : tets) {
    for (int a = 0; a < 4; ++a) {
      for (int b = a + 1; b < 4; ++b) {
        const int lo = std::min(t[a], t[b]), hi = std::max(t[a], t[b]);
        const std::uint64_t key =
            (static_cast<std::uint64_t>(static_cast<std::uint32_t>(lo)) << 32) |
            static_cast<std::uint32_t>(hi);
        if (seen.insert(key).second) out.push_back({lo, hi});
      }
    }
  }
  return out;
}

Lame lame(double e, double nu) {
  if (!(e > 0) || !(nu >= 0 && nu < 0.5)) {
    throw std::invalid_argument("lame: need E > 0 and 0 <= nu < 0.5");
  }
  return {e / (2 * (1 + nu)), e * nu / ((1 + nu) * (1 - 2 * nu))};
}

double sphere_penetration(std::span<const Eigen::Vector3d> positions,
                          std::span<const mesh::Triangle> triangles, const Eigen::Vector3d& centre,
                          double radius) {
  double nearest2 = std::numeric_limits<double>::infinity();
  double winding = 0;
  for (const auto& t : triangles) {
    const Eigen::Vector3d& a = positions[static_cast<std::size_t>(t[0])];
    const Eigen::Vector3d& b = positions[static_cast<std::size_t>(t[1])];
    const Eigen::Vector3d& c = positions[static_cast<std::size_t>(t[2])];
    nearest2 = std::min(
        nearest2, (collision::geometry::closest_point_on_triangle(centre, a, b, c).point - centre)
                      .squaredNorm());
    winding += collision::geometry::solid_angle(centre, a, b, c);
  }
  if (triangles.empty()) return 0;
  const double distance = std::sqrt(nearest2);
  const bool inside = winding / (4 * std::numbers::pi) > 0.5;
  return inside ? radius + distance : std::max(0.0, radius - distance);
}

scene::Trajectory press_path(const Eigen::Vector3d& start, const Eigen::Vector3d& top,
                             double radius, double depth, const PressTiming& t) {
  const Eigen::Vector3d above{top.x(), top.y(), start.z()};
  const Eigen::Vector3d touch = top + Eigen::Vector3d(0, 0, radius);
  const Eigen::Vector3d pressed = touch - Eigen::Vector3d(0, 0, depth);
  return scene::Trajectory({{0.0, above},
                            {t.touch_s, touch},
                            {t.press_s, pressed},
                            {t.hold_s, pressed},
                            {t.release_s, above},
                            {t.end_s, above}});
}

}  // namespace hvss::bench
