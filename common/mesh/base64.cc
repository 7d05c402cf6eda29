#include "common/mesh/base64.h"

#include <array>

namespace hvss::mesh::detail {
namespace {

constexpr std::array<std::int8_t, 256> make_table() {
  std::array<std::int8_t, 256> t{};
  for (auto& v : t) v = -1;
  constexpr std::string_view alphabet =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  for (std::size_t i = 0; i < alphabet.size(); ++i) {
    t[static_cast<unsigned char>(alphabet[i])] = static_cast<std::int8_t>(i);
  }
  return t;
}

constexpr auto kTable = make_table();

}  // namespace

std::optional<std::vector<std::uint8_t>> decode_base64(std::string_view text) {
  std::vector<std::uint8_t> out;
  out.reserve(text.size() / 4 * 3);
  std::uint32_t group = 0;
  int filled = 0;  // sextets in group
  int padding = 0;
  for (const char c : text) {
    if (c == ' ' || c == '\n' || c == '\r' || c == '\t') continue;
    if (c == '=') {
      // "xx==" or "xxx=": flush what the group holds, then start a fresh block.
      if (filled < 2) return std::nullopt;
      ++padding;
      if (filled + padding == 4) {
        group <<= 6 * padding;
        out.push_back(static_cast<std::uint8_t>(group >> 16));
        if (filled == 3) out.push_back(static_cast<std::uint8_t>(group >> 8));
        group = 0;
        filled = 0;
        padding = 0;
      }
      continue;
    }
    if (padding != 0) return std::nullopt;
    const std::int8_t v = kTable[static_cast<unsigned char>(c)];
    if (v < 0) return std::nullopt;
    group = (group << 6) | static_cast<std::uint32_t>(v);
    if (++filled == 4) {
      out.push_back(static_cast<std::uint8_t>(group >> 16));
      out.push_back(static_cast<std::uint8_t>(group >> 8));
      out.push_back(static_cast<std::uint8_t>(group));
      group = 0;
      filled = 0;
    }
  }
  if (filled != 0 || padding != 0) return std::nullopt;
  return out;
}

}  // namespace hvss::mesh::detail
