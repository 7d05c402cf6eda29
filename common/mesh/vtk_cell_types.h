#pragma once
// VTK cell type codes shared by the legacy and the XML reader. Internal to hvss_mesh.

#include <cstdint>

namespace hvss::mesh::detail {

inline constexpr std::int64_t kVtkTriangle = 5;
inline constexpr std::int64_t kVtkTetra = 10;

}  // namespace hvss::mesh::detail
