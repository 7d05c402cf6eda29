#include "common/mesh/node_tag_map.h"

#include <algorithm>
#include <string>

namespace hvss::mesh::detail {

void NodeTagMap::build(const TextCursor& cursor) {
  if (tags_.empty()) return;
  const auto [lo, hi] = std::minmax_element(tags_.begin(), tags_.end());
  min_tag_ = *lo;
  // A dense table costs 4 bytes per possible tag; accept it while it is a few times the node count.
  const auto span = static_cast<std::uint64_t>(*hi) - static_cast<std::uint64_t>(*lo);
  use_dense_ = span < 4 * tags_.size() + 1024;
  auto duplicate = [&](std::size_t i, Index first) {
    cursor.fail_at(lines_[i], "node tag " + std::to_string(tags_[i]) +
                                  " is defined twice (first at line " +
                                  std::to_string(lines_[static_cast<std::size_t>(first)]) + ")");
  };
  if (use_dense_) {
    dense_.assign(span + 1, -1);
    for (std::size_t i = 0; i < tags_.size(); ++i) {
      Index& slot =
          dense_[static_cast<std::uint64_t>(tags_[i]) - static_cast<std::uint64_t>(min_tag_)];
      if (slot >= 0) duplicate(i, slot);
      slot = static_cast<Index>(i);
    }
  } else {
    sparse_.reserve(tags_.size());
    for (std::size_t i = 0; i < tags_.size(); ++i) {
      auto [it, inserted] = sparse_.emplace(tags_[i], static_cast<Index>(i));
      if (!inserted) duplicate(i, it->second);
    }
  }
  // Only the index is needed from here on.
  tags_ = {};
}

std::optional<Index> NodeTagMap::find(std::int64_t tag) const {
  if (use_dense_) {
    // Unsigned difference: well defined for any pair of int64 tags.
    const std::uint64_t offset =
        static_cast<std::uint64_t>(tag) - static_cast<std::uint64_t>(min_tag_);
    if (tag < min_tag_ || offset >= dense_.size()) return std::nullopt;
    const Index i = dense_[offset];
    if (i < 0) return std::nullopt;
    return i;
  }
  const auto it = sparse_.find(tag);
  if (it == sparse_.end()) return std::nullopt;
  return it->second;
}

}  // namespace hvss::mesh::detail
