#pragma once
// Decodes the PNG screenshots Chromium's DevTools returns (8-bit RGB or RGBA, not interlaced),
// so a test can compare regions of two screenshots. Header-only; zlib inflates the image data.

#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

namespace hvss::testing {

struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // 3 bytes per pixel, rows top to bottom

  const uint8_t* at(int x, int y) const {
    return &rgb[3 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                     static_cast<std::size_t>(x))];
  }
};

inline Image decode_png(const std::string& png) {
  auto u32 = [&](std::size_t at) {
    return (static_cast<uint32_t>(static_cast<uint8_t>(png[at])) << 24) |
           (static_cast<uint32_t>(static_cast<uint8_t>(png[at + 1])) << 16) |
           (static_cast<uint32_t>(static_cast<uint8_t>(png[at + 2])) << 8) |
           static_cast<uint32_t>(static_cast<uint8_t>(png[at + 3]));
  };
  if (png.size() < 8 || png.compare(0, 8, std::string("\x89PNG\r\n\x1a\n", 8)) != 0)
    throw std::runtime_error("not a PNG");
  Image img;
  int channels = 0;
  std::string idat;
  for (std::size_t at = 8; at + 8 <= png.size();) {
    const uint32_t len = u32(at);
    const std::string type = png.substr(at + 4, 4);
    if (at + 12 + len > png.size()) throw std::runtime_error("PNG chunk past the end");
    if (type == "IHDR") {
      img.width = static_cast<int>(u32(at + 8));
      img.height = static_cast<int>(u32(at + 12));
      const int depth = static_cast<uint8_t>(png[at + 16]),
                colour = static_cast<uint8_t>(png[at + 17]);
      const int interlace = static_cast<uint8_t>(png[at + 20]);
      if (depth != 8 || (colour != 2 && colour != 6) || interlace != 0)
        throw std::runtime_error("PNG: only 8-bit RGB/RGBA, not interlaced");
      channels = colour == 6 ? 4 : 3;
    } else if (type == "IDAT") {
      idat.append(png, at + 8, len);
    } else if (type == "IEND") {
      break;
    }
    at += 12 + len;
  }
  if (channels == 0) throw std::runtime_error("PNG without IHDR");
  const std::size_t stride = static_cast<std::size_t>(img.width) * channels;
  std::vector<uint8_t> raw((stride + 1) * static_cast<std::size_t>(img.height));
  uLongf size = raw.size();
  if (uncompress(raw.data(), &size, reinterpret_cast<const Bytef*>(idat.data()), idat.size()) !=
          Z_OK ||
      size != raw.size())
    throw std::runtime_error("PNG: image data does not inflate to its size");
  // Undo the per-row filters (PNG spec, section 9).
  std::vector<uint8_t> pixels(stride * static_cast<std::size_t>(img.height));
  for (int y = 0; y < img.height; ++y) {
    const uint8_t filter = raw[static_cast<std::size_t>(y) * (stride + 1)];
    const uint8_t* in = &raw[static_cast<std::size_t>(y) * (stride + 1) + 1];
    uint8_t* out = &pixels[static_cast<std::size_t>(y) * stride];
    const uint8_t* up = y > 0 ? out - stride : nullptr;
    for (std::size_t i = 0; i < stride; ++i) {
      const int a = i >= static_cast<std::size_t>(channels) ? out[i - channels] : 0;
      const int b = up ? up[i] : 0;
      const int c = up && i >= static_cast<std::size_t>(channels) ? up[i - channels] : 0;
      int v = in[i];
      switch (filter) {
        case 0:
          break;
        case 1:
          v += a;
          break;
        case 2:
          v += b;
          break;
        case 3:
          v += (a + b) / 2;
          break;
        case 4: {
          const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
          v += pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
          break;
        }
        default:
          throw std::runtime_error("PNG: unknown row filter");
      }
      out[i] = static_cast<uint8_t>(v);
    }
  }
  img.rgb.resize(3 * static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height));
  for (std::size_t p = 0; p < static_cast<std::size_t>(img.width) * img.height; ++p) {
    for (int c = 0; c < 3; ++c) img.rgb[3 * p + c] = pixels[p * channels + c];
  }
  return img;
}

// Mean absolute difference per channel (0-255) over the box [x0, x1) x [y0, y1), clipped.
inline double mean_difference(const Image& a, const Image& b, int x0, int y0, int x1, int y1) {
  x0 = std::max(0, x0);
  y0 = std::max(0, y0);
  x1 = std::min({x1, a.width, b.width});
  y1 = std::min({y1, a.height, b.height});
  double sum = 0;
  std::size_t n = 0;
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      for (int c = 0; c < 3; ++c) sum += std::abs(int(a.at(x, y)[c]) - int(b.at(x, y)[c]));
      n += 3;
    }
  }
  return n ? sum / static_cast<double>(n) : 0.0;
}

}  // namespace hvss::testing
