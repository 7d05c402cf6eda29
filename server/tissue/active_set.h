#pragma once
// The part of a model one step integrates (region sleeping, active_region.h): per constraint
// family the constraints with at least one awake node, the nodes whose entries the solve touches,
// and the mask of nodes held still (fixed, or asleep) that the implicit solve treats as Dirichlet
// nodes exactly as it treats fixed nodes (Baraff & Witkin 1998, Sec. 5.3: their rows and columns
// are filtered out of the system).

#include <cstddef>
#include <cstdint>
#include <span>

namespace hvss::tissue {

// The indices a pass visits: 0..n-1 (everything), or an explicit ascending list.
class IndexList {
 public:
  static IndexList all(std::size_t n) { return IndexList(nullptr, n); }
  static IndexList of(std::span<const int> list) { return IndexList(list.data(), list.size()); }
  std::size_t size() const { return size_; }
  int operator[](std::size_t k) const { return list_ ? list_[k] : static_cast<int>(k); }

 private:
  IndexList(const int* list, std::size_t size) : list_(list), size_(size) {}
  const int* list_;
  std::size_t size_;
};

struct ActiveSet {
  IndexList distance = IndexList::all(0), area = IndexList::all(0), volume = IndexList::all(0),
            bindings = IndexList::all(0), corotational = IndexList::all(0);
  // Nodes the solve's vector loops visit: every node not in `frozen` must be in it (frozen nodes
  // may be, their entries stay zero).
  IndexList nodes = IndexList::all(0);
  std::span<const std::uint8_t> frozen;  // per node: 1 = fixed or asleep (a Dirichlet node)
};

}  // namespace hvss::tissue
