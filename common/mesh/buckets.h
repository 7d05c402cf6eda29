#pragma once
// A counting sort of items by a small integer key (a vertex index), shared by the mesh topology
// passes (boundary_surface.cc, pinched_vertices.cc).

#include <cstdint>
#include <numeric>
#include <vector>

namespace hvss::mesh {

// Items grouped by a small integer key (a vertex index) with one counting sort: the items of key
// k are order[start[k] .. start[k + 1]). Linear time, where a comparison sort of 4T faces would be
// the bottleneck; the small per-vertex groups are then cheap to sort.
struct Buckets {
  std::vector<std::uint32_t> start;
  std::vector<std::uint32_t> order;
};

template <class KeyOf>
Buckets bucket_by(std::size_t keys, std::size_t n, KeyOf key_of) {
  Buckets b;
  b.start.assign(keys + 1, 0);
  for (std::size_t i = 0; i < n; ++i) ++b.start[static_cast<std::size_t>(key_of(i)) + 1];
  std::partial_sum(b.start.begin(), b.start.end(), b.start.begin());
  std::vector<std::uint32_t> fill(b.start.begin(), b.start.end() - 1);
  b.order.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    b.order[fill[static_cast<std::size_t>(key_of(i))]++] = static_cast<std::uint32_t>(i);
  }
  return b;
}

}  // namespace hvss::mesh
