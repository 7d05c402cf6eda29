#pragma once
// Maps the node tags a file uses (arbitrary, possibly sparse: Gmsh, TetGen) to 0-based point
// indices. Internal to hvss_mesh.

#include "common/mesh/tet_mesh.h"
#include "common/mesh/text_cursor.h"

#include <cstdint>
#include <optional>
#include <unordered_map>
#include <vector>

namespace hvss::mesh::detail {

class NodeTagMap {
 public:
  // Tags are collected first and indexed once, so the lookup can pick a dense table when the
  // tags are nearly contiguous (the common case) and a hash map only for sparse ones.
  void add(std::int64_t tag, int line) {
    tags_.push_back(tag);
    lines_.push_back(line);
  }
  void reserve(std::size_t n) {
    tags_.reserve(n);
    lines_.reserve(n);
  }
  // Builds the index; a repeated tag is an error at the line that repeats it.
  void build(const TextCursor& cursor);
  std::optional<Index> find(std::int64_t tag) const;

 private:
  std::vector<std::int64_t> tags_;
  std::vector<int> lines_;
  std::int64_t min_tag_ = 0;
  std::vector<Index> dense_;
  std::unordered_map<std::int64_t, Index> sparse_;
  bool use_dense_ = true;
};

}  // namespace hvss::mesh::detail
