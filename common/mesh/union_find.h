#pragma once
// Disjoint sets with path halving, for the mesh topology passes (boundary_surface.cc,
// pinched_vertices.cc).

#include <cstddef>
#include <numeric>
#include <vector>

namespace hvss::mesh {

class UnionFind {
 public:
  explicit UnionFind(std::size_t n) : parent_(n) {
    std::iota(parent_.begin(), parent_.end(), std::size_t{0});
  }
  std::size_t find(std::size_t x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  void unite(std::size_t a, std::size_t b) { parent_[find(a)] = find(b); }

 private:
  std::vector<std::size_t> parent_;
};

}  // namespace hvss::mesh
