#pragma once
// TetGen .node/.ele reader. Point numbers may start at 0 or 1 (whatever the .node file uses);
// 10-node elements keep their four corners. The result is not validated yet.

#include "common/mesh/mesh_loader.h"

#include <filesystem>
#include <string_view>

namespace hvss::mesh {

// Both files from memory; the names only appear in messages. Throws MeshError.
LoadedMesh read_tetgen(std::string_view node_content, std::string_view node_name,
                       std::string_view ele_content, std::string_view ele_name);

// True for a path ending in .node or .ele.
bool is_tetgen_path(const std::filesystem::path& file);

// Given x.node or x.ele, returns {x.node, x.ele}.
std::pair<std::filesystem::path, std::filesystem::path> tetgen_pair(
    const std::filesystem::path& file);

}  // namespace hvss::mesh
