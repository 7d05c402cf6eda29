#pragma once
// Base64 decoding for VTK XML inline "binary" DataArrays. Internal to hvss_mesh.
// Own decoder: RFC 4648 decoders reject VTK's mid-stream padding (below); libb64 skips bad bytes.

#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

namespace hvss::mesh::detail {

// Decodes text, ignoring whitespace. Padding may end one block and another may follow, because
// VTK writers may encode the size header and the payload as separate base64 blocks. Returns
// nullopt on a character outside the alphabet or a dangling partial group.
std::optional<std::vector<std::uint8_t>> decode_base64(std::string_view text);

}  // namespace hvss::mesh::detail
