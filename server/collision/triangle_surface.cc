#include "server/collision/triangle_surface.h"

#include "server/collision/triangle_geometry.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <utility>

namespace hvss::collision {

namespace {

constexpr int kLeafSize = 4;
// A median split halves every level, so 128 entries is far more than any mesh can need.
constexpr int kStackSize = 128;

// Oblique, mutually far apart directions with irrational-looking ratios: meshes built on axis
// grids (boxes, slabs, voxel-like scans) never line up with them.
const std::array<Eigen::Vector3d, 3>& ray_directions() {
  static const std::array<Eigen::Vector3d, 3> dirs = {
      Eigen::Vector3d(0.31415926, 0.27182818, 0.90929743).normalized(),
      Eigen::Vector3d(-0.70710678, 0.57735027, -0.41421356).normalized(),
      Eigen::Vector3d(0.14142136, -0.93819660, 0.31622777).normalized()};
  return dirs;
}

// Does the ray o + t*d, t >= 0, meet the box? (slab test)
bool ray_hits_box(const Eigen::Vector3d& o, const Eigen::Vector3d& inv_d,
                  const Eigen::AlignedBox3d& box) {
  double t_near = 0.0;
  double t_far = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    double t1 = (box.min()[i] - o[i]) * inv_d[i];
    double t2 = (box.max()[i] - o[i]) * inv_d[i];
    if (t1 > t2) std::swap(t1, t2);
    t_near = std::max(t_near, t1);
    t_far = std::min(t_far, t2);
    if (t_near > t_far) return false;
  }
  return true;
}

// Does the segment from + t*d, t in [0, t_max], meet the box?
bool segment_hits_box(const Eigen::Vector3d& from, const Eigen::Vector3d& d, double t_max,
                      const Eigen::AlignedBox3d& box) {
  double t_near = 0.0;
  double t_far = t_max;
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0.0) {
      if (from[i] < box.min()[i] || from[i] > box.max()[i]) return false;
      continue;
    }
    double t1 = (box.min()[i] - from[i]) / d[i];
    double t2 = (box.max()[i] - from[i]) / d[i];
    if (t1 > t2) std::swap(t1, t2);
    t_near = std::max(t_near, t1);
    t_far = std::min(t_far, t2);
    if (t_near > t_far) return false;
  }
  return true;
}

Eigen::AlignedBox3d inflated(const Eigen::AlignedBox3d& box, double r) {
  const Eigen::Vector3d pad = Eigen::Vector3d::Constant(r);
  return {box.min() - pad, box.max() + pad};
}

}  // namespace

TriangleSurface::TriangleSurface(std::vector<Eigen::Vector3d> vertices,
                                 std::vector<mesh::Triangle> triangles)
    : vertices_(std::move(vertices)), triangles_(std::move(triangles)) {
  if (triangles_.empty()) throw std::invalid_argument("TriangleSurface: no triangles");
  const auto n_vertices = static_cast<mesh::Index>(vertices_.size());
  for (const auto& tri : triangles_) {
    for (const mesh::Index v : tri) {
      if (v < 0 || v >= n_vertices) {
        throw std::out_of_range("TriangleSurface: triangle index out of range");
      }
    }
  }

  // Closed = every undirected edge used exactly twice.
  std::vector<std::pair<mesh::Index, mesh::Index>> edges;
  edges.reserve(triangles_.size() * 3);
  for (const auto& tri : triangles_) {
    for (int k = 0; k < 3; ++k) {
      edges.emplace_back(std::minmax(tri[k], tri[(k + 1) % 3]));
    }
  }
  std::sort(edges.begin(), edges.end());
  closed_ = true;
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && edges[j] == edges[i]) ++j;
    if (j - i != 2) closed_ = false;
    i = j;
  }

  const int n = static_cast<int>(triangles_.size());
  order_.resize(n);
  std::vector<Eigen::Vector3d> centroids(n);
  for (int t = 0; t < n; ++t) {
    order_[t] = t;
    const auto& tri = triangles_[t];
    centroids[t] = (vertices_[tri[0]] + vertices_[tri[1]] + vertices_[tri[2]]) / 3.0;
  }
  nodes_.reserve(2 * (n / kLeafSize + 1));
  build(0, n, centroids);
  refit();
  update_orientation();
}

int TriangleSurface::build(int first, int count, std::vector<Eigen::Vector3d>& centroids) {
  const int id = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  if (count <= kLeafSize) {
    nodes_[id].first = first;
    nodes_[id].count = count;
    return id;
  }
  // Median split on the longest axis of the centroids' box: balanced, so depth stays log2(n).
  Eigen::AlignedBox3d cbox;
  for (int i = first; i < first + count; ++i) cbox.extend(centroids[order_[i]]);
  int axis = 0;
  cbox.sizes().maxCoeff(&axis);
  const int mid = first + count / 2;
  std::nth_element(order_.begin() + first, order_.begin() + mid, order_.begin() + first + count,
                   [&](int x, int y) { return centroids[x][axis] < centroids[y][axis]; });
  const int left = build(first, mid - first, centroids);
  const int right = build(mid, first + count - mid, centroids);
  nodes_[id].left = left;
  nodes_[id].right = right;
  return id;
}

Eigen::AlignedBox3d TriangleSurface::triangle_box(int t) const {
  const auto& tri = triangles_[t];
  Eigen::AlignedBox3d box(vertices_[tri[0]]);
  box.extend(vertices_[tri[1]]);
  box.extend(vertices_[tri[2]]);
  return box;
}

void TriangleSurface::refit() {
  // Children are stored after their parent, so one reverse sweep is a bottom-up refit.
  for (auto it = nodes_.rbegin(); it != nodes_.rend(); ++it) {
    Node& node = *it;
    if (node.left < 0) {
      node.box.setEmpty();
      for (int i = node.first; i < node.first + node.count; ++i) {
        node.box.extend(triangle_box(order_[i]));
      }
    } else {
      node.box = nodes_[node.left].box.merged(nodes_[node.right].box);
    }
  }
}

void TriangleSurface::update_orientation() {
  // Divergence theorem: sum of signed tetrahedra (origin, a, b, c) is the enclosed volume.
  double six_volume = 0.0;
  for (const auto& tri : triangles_) {
    six_volume += vertices_[tri[0]].dot(vertices_[tri[1]].cross(vertices_[tri[2]]));
  }
  orientation_ = six_volume < 0.0 ? -1.0 : 1.0;
  volume_abs_ = std::abs(six_volume) / 6.0;
}

void TriangleSurface::set_vertices(std::span<const Eigen::Vector3d> vertices) {
  if (vertices.size() != vertices_.size()) {
    throw std::invalid_argument("TriangleSurface::set_vertices: vertex count changed");
  }
  std::copy(vertices.begin(), vertices.end(), vertices_.begin());
  refit();
  update_orientation();
}

Eigen::Vector3d TriangleSurface::outward_normal(int t) const {
  const auto& tri = triangles_[t];
  const Eigen::Vector3d n =
      (vertices_[tri[1]] - vertices_[tri[0]]).cross(vertices_[tri[2]] - vertices_[tri[0]]);
  const double len = n.norm();
  if (len == 0.0) return Eigen::Vector3d::Zero();
  return orientation_ * n / len;
}

std::optional<bool> TriangleSurface::ray_parity(const Eigen::Vector3d& p,
                                                const Eigen::Vector3d& dir) const {
  const Eigen::Vector3d inv_d = dir.cwiseInverse();
  std::array<int, kStackSize> stack{};
  int top = 0;
  stack[top++] = 0;
  bool inside = false;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (!ray_hits_box(p, inv_d, node.box)) continue;
    if (node.left >= 0) {
      stack[top++] = node.left;
      stack[top++] = node.right;
      continue;
    }
    for (int i = node.first; i < node.first + node.count; ++i) {
      const auto& tri = triangles_[order_[i]];
      const geometry::RayHit hit =
          geometry::ray_triangle(p, dir, vertices_[tri[0]], vertices_[tri[1]], vertices_[tri[2]]);
      if (hit.degenerate) return std::nullopt;
      if (hit.hit) inside = !inside;
    }
  }
  return inside;
}

double TriangleSurface::winding_number(const Eigen::Vector3d& p) const {
  double total = 0.0;
  for (const auto& tri : triangles_) {
    total += geometry::solid_angle(p, vertices_[tri[0]], vertices_[tri[1]], vertices_[tri[2]]);
  }
  return orientation_ * total / (4.0 * std::numbers::pi);
}

bool TriangleSurface::contains(const Eigen::Vector3d& p) const {
  if (!bounds().contains(p)) return false;
  for (const Eigen::Vector3d& dir : ray_directions()) {
    if (const auto parity = ray_parity(p, dir)) return *parity;
  }
  // Every ray was ambiguous (p on or extremely near the surface, or a pathological mesh): the
  // winding number is continuous away from the surface and needs no special cases.
  return winding_number(p) >= 0.5;
}

SurfacePoint TriangleSurface::closest(const Eigen::Vector3d& p) const {
  SurfacePoint best;
  double best_d2 = std::numeric_limits<double>::infinity();
  std::array<int, kStackSize> stack{};
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (node.box.squaredExteriorDistance(p) >= best_d2) continue;
    if (node.left >= 0) {
      // Push the farther child first so the nearer one is searched first and prunes more.
      const double dl = nodes_[node.left].box.squaredExteriorDistance(p);
      const double dr = nodes_[node.right].box.squaredExteriorDistance(p);
      if (dl < dr) {
        stack[top++] = node.right;
        stack[top++] = node.left;
      } else {
        stack[top++] = node.left;
        stack[top++] = node.right;
      }
      continue;
    }
    for (int i = node.first; i < node.first + node.count; ++i) {
      const int t = order_[i];
      const auto& tri = triangles_[t];
      const geometry::ClosestPoint cp = geometry::closest_point_on_triangle(
          p, vertices_[tri[0]], vertices_[tri[1]], vertices_[tri[2]]);
      const double d2 = (cp.point - p).squaredNorm();
      if (d2 < best_d2) {
        best_d2 = d2;
        best.triangle = t;
        best.point = cp.point;
        best.barycentric = cp.barycentric;
      }
    }
  }
  best.distance = std::sqrt(best_d2);
  return best;
}

bool TriangleSurface::any_within(const Eigen::Vector3d& p, double r) const {
  const double r2 = r * r;
  std::array<int, kStackSize> stack{};
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (node.box.squaredExteriorDistance(p) >= r2) continue;
    if (node.left >= 0) {
      stack[top++] = node.left;
      stack[top++] = node.right;
      continue;
    }
    for (int i = node.first; i < node.first + node.count; ++i) {
      const auto& tri = triangles_[order_[i]];
      const geometry::ClosestPoint cp = geometry::closest_point_on_triangle(
          p, vertices_[tri[0]], vertices_[tri[1]], vertices_[tri[2]]);
      if ((cp.point - p).squaredNorm() < r2) return true;
    }
  }
  return false;
}

void TriangleSurface::for_each_candidate(const Eigen::Vector3d& p, double r,
                                         const std::function<void(int)>& fn) const {
  const double r2 = r * r;
  std::array<int, kStackSize> stack{};
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (node.box.squaredExteriorDistance(p) > r2) continue;
    if (node.left >= 0) {
      stack[top++] = node.left;
      stack[top++] = node.right;
      continue;
    }
    for (int i = node.first; i < node.first + node.count; ++i) fn(order_[i]);
  }
}

std::optional<double> TriangleSurface::sweep(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                                             double r) const {
  const Eigen::Vector3d d = to - from;
  double best = std::numeric_limits<double>::infinity();
  std::array<int, kStackSize> stack{};
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    // Only the part of the motion before the best contact so far can still improve it.
    if (!segment_hits_box(from, d, std::min(best, 1.0), inflated(node.box, r))) continue;
    if (node.left >= 0) {
      stack[top++] = node.left;
      stack[top++] = node.right;
      continue;
    }
    for (int i = node.first; i < node.first + node.count; ++i) {
      const auto& tri = triangles_[order_[i]];
      if (const auto t = geometry::sphere_triangle_toi(from, to, r, vertices_[tri[0]],
                                                       vertices_[tri[1]], vertices_[tri[2]])) {
        best = std::min(best, *t);
      }
    }
  }
  if (best > 1.0) return std::nullopt;
  return best;
}

}  // namespace hvss::collision
