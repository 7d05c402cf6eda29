#include "common/mesh/vtu_reader.h"

#include "common/mesh/base64.h"
#include "common/mesh/mesh_error.h"
#include "common/mesh/text_cursor.h"
#include "common/mesh/vtk_cell_types.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

namespace hvss::mesh {
namespace {

using detail::TextCursor;

std::string str(std::int64_t v) { return std::to_string(v); }

// Just enough XML for VTK files: tags with attributes, comments and processing instructions.
struct XmlTag {
  std::string_view name;
  std::string_view attributes;
  bool closing = false;
  bool self_closing = false;
  std::size_t begin = 0;  // offset of '<'
  std::size_t end = 0;    // offset one past '>'
};

class Reader {
 public:
  Reader(std::string_view text, std::string_view source) : text_(text), source_(source) {}

  int line_at(std::size_t offset) const {
    offset = std::min(offset, text_.size());
    return 1 + static_cast<int>(std::count(text_.begin(), text_.begin() + offset, '\n'));
  }

  [[noreturn]] void fail(std::size_t offset, std::string_view message) const {
    throw MeshError(std::string(source_) + ":" + std::to_string(line_at(offset)) + ": " +
                    std::string(message));
  }

  std::optional<XmlTag> next_tag() {
    for (;;) {
      const std::size_t lt = text_.find('<', pos_);
      if (lt == std::string_view::npos) return std::nullopt;
      if (text_.substr(lt, 4) == "<!--") {
        pos_ = skip_past(lt, "-->", "comment");
        continue;
      }
      if (text_.substr(lt, 2) == "<?") {
        pos_ = skip_past(lt, "?>", "processing instruction");
        continue;
      }
      if (text_.substr(lt, 2) == "<!") {
        pos_ = skip_past(lt, ">", "declaration");
        continue;
      }
      XmlTag tag;
      tag.begin = lt;
      std::size_t p = lt + 1;
      if (p < text_.size() && text_[p] == '/') {
        tag.closing = true;
        ++p;
      }
      const std::size_t name_begin = p;
      while (p < text_.size() && !std::strchr(" \t\r\n/>", text_[p])) ++p;
      tag.name = text_.substr(name_begin, p - name_begin);
      // '>' may appear inside a quoted attribute value.
      const std::size_t attr_begin = p;
      char quote = 0;
      while (p < text_.size() && (quote != 0 || text_[p] != '>')) {
        if (quote != 0 && text_[p] == quote) {
          quote = 0;
        } else if (quote == 0 && (text_[p] == '"' || text_[p] == '\'')) {
          quote = text_[p];
        }
        ++p;
      }
      if (p >= text_.size())
        fail(lt, "tag <" + std::string(tag.name) + "> is not closed (truncated file?)");
      tag.self_closing = p > attr_begin && text_[p - 1] == '/';
      tag.attributes = text_.substr(attr_begin, p - attr_begin - (tag.self_closing ? 1 : 0));
      tag.end = p + 1;
      pos_ = tag.end;
      return tag;
    }
  }

  // Text up to the closing tag; the scanner continues after it.
  std::string_view element_text(const XmlTag& open, std::string_view closing) {
    const std::size_t close = text_.find(closing, open.end);
    if (close == std::string_view::npos) {
      fail(open.begin, "<" + std::string(open.name) + "> is not closed (truncated file?)");
    }
    pos_ = close;
    return text_.substr(open.end, close - open.end);
  }

  std::optional<std::string_view> attribute(const XmlTag& tag, std::string_view key) const {
    std::string_view a = tag.attributes;
    std::size_t p = 0;
    while (p < a.size()) {
      while (p < a.size() && std::strchr(" \t\r\n", a[p])) ++p;
      const std::size_t name_begin = p;
      while (p < a.size() && !std::strchr(" \t\r\n=", a[p])) ++p;
      const std::string_view name = a.substr(name_begin, p - name_begin);
      while (p < a.size() && std::strchr(" \t\r\n", a[p])) ++p;
      if (p >= a.size() || a[p] != '=') {
        if (name.empty()) break;
        continue;  // attribute without value
      }
      ++p;
      while (p < a.size() && std::strchr(" \t\r\n", a[p])) ++p;
      if (p >= a.size() || (a[p] != '"' && a[p] != '\''))
        fail(tag.begin, "malformed attribute in <" + std::string(tag.name) + ">");
      const char quote = a[p++];
      const std::size_t value_begin = p;
      const std::size_t value_end = a.find(quote, p);
      if (value_end == std::string_view::npos)
        fail(tag.begin, "unterminated attribute value in <" + std::string(tag.name) + ">");
      if (name == key) return a.substr(value_begin, value_end - value_begin);
      p = value_end + 1;
    }
    return std::nullopt;
  }

  std::string_view source() const { return source_; }
  std::string_view text() const { return text_; }

 private:
  std::size_t skip_past(std::size_t from, std::string_view end, const char* what) const {
    const std::size_t p = text_.find(end, from);
    if (p == std::string_view::npos)
      fail(from, std::string(what) + " is not closed (truncated file?)");
    return p + end.size();
  }

  std::string_view text_;
  std::string_view source_;
  std::size_t pos_ = 0;
};

enum class Scalar { kF32, kF64, kI8, kU8, kI16, kU16, kI32, kU32, kI64, kU64 };

std::optional<Scalar> scalar_type(std::string_view name) {
  if (name == "Float32") return Scalar::kF32;
  if (name == "Float64") return Scalar::kF64;
  if (name == "Int8") return Scalar::kI8;
  if (name == "UInt8") return Scalar::kU8;
  if (name == "Int16") return Scalar::kI16;
  if (name == "UInt16") return Scalar::kU16;
  if (name == "Int32") return Scalar::kI32;
  if (name == "UInt32") return Scalar::kU32;
  if (name == "Int64") return Scalar::kI64;
  if (name == "UInt64") return Scalar::kU64;
  return std::nullopt;
}

std::size_t scalar_size(Scalar s) {
  switch (s) {
    case Scalar::kI8:
    case Scalar::kU8:
      return 1;
    case Scalar::kI16:
    case Scalar::kU16:
      return 2;
    case Scalar::kF32:
    case Scalar::kI32:
    case Scalar::kU32:
      return 4;
    default:
      return 8;
  }
}

// Reads one value of `size` bytes stored in the file's byte order.
template <class V>
V load(const std::uint8_t* p, bool swap) {
  std::array<std::uint8_t, sizeof(V)> bytes;
  std::memcpy(bytes.data(), p, sizeof(V));
  if (swap) std::reverse(bytes.begin(), bytes.end());
  return std::bit_cast<V>(bytes);
}

struct ArrayInfo {
  std::string name;  // for messages: "Points", "connectivity"...
  XmlTag tag;
  std::string_view text;
  std::size_t text_offset = 0;
};

struct FileInfo {
  bool swap = false;            // file byte order differs from ours
  std::size_t header_size = 4;  // UInt32 or UInt64 size header of binary arrays
};

// Decodes a DataArray into doubles (points) or int64 (cells): one template for both keeps the
// ASCII and binary paths identical for every element type.
template <class T>
std::vector<T> decode(Reader& r, const FileInfo& file, const ArrayInfo& a) {
  const std::string_view type_name = r.attribute(a.tag, "type").value_or("");
  const auto type = scalar_type(type_name);
  if (!type) {
    r.fail(a.tag.begin,
           "DataArray '" + a.name + "': unsupported type '" + std::string(type_name) + "'");
  }
  if (std::is_integral_v<T> && (*type == Scalar::kF32 || *type == Scalar::kF64)) {
    r.fail(a.tag.begin,
           "DataArray '" + a.name + "' must have an integer type, not " + std::string(type_name));
  }
  const std::string_view format = r.attribute(a.tag, "format").value_or("ascii");
  std::vector<T> values;
  if (format == "ascii") {
    TextCursor cur(a.text, r.source(), r.line_at(a.text_offset));
    const std::string what = "DataArray '" + a.name + "' value";
    while (!cur.at_end()) {
      if constexpr (std::is_integral_v<T>) {
        values.push_back(cur.integer(what));
      } else {
        values.push_back(cur.real(what));
      }
    }
    return values;
  }
  if (format == "appended") {
    r.fail(a.tag.begin, "DataArray '" + a.name +
                            "' uses appended data (format=\"appended\"), which is not supported; "
                            "save the file with ascii or inline binary DataArrays");
  }
  if (format != "binary") {
    r.fail(a.tag.begin, "DataArray '" + a.name + "': unknown format '" + std::string(format) + "'");
  }
  const auto bytes = detail::decode_base64(a.text);
  if (!bytes) r.fail(a.text_offset, "DataArray '" + a.name + "': invalid base64 data");
  if (bytes->size() < file.header_size) {
    r.fail(a.text_offset,
           "DataArray '" + a.name + "': binary data shorter than its size header (truncated?)");
  }
  const std::uint64_t payload = file.header_size == 4
                                    ? load<std::uint32_t>(bytes->data(), file.swap)
                                    : load<std::uint64_t>(bytes->data(), file.swap);
  const std::size_t size = scalar_size(*type);
  if (payload > bytes->size() - file.header_size) {
    r.fail(a.text_offset, "DataArray '" + a.name + "': header announces " +
                              str(std::int64_t(payload)) + " bytes but only " +
                              str(std::int64_t(bytes->size() - file.header_size)) +
                              " follow (truncated?)");
  }
  if (payload % size != 0) {
    r.fail(a.text_offset, "DataArray '" + a.name + "': " + str(std::int64_t(payload)) +
                              " bytes is not a whole number of " + std::string(type_name) +
                              " values");
  }
  const std::size_t n = payload / size;
  values.reserve(n);
  const std::uint8_t* p = bytes->data() + file.header_size;
  for (std::size_t i = 0; i < n; ++i, p += size) {
    switch (*type) {
      case Scalar::kF32:
        values.push_back(static_cast<T>(load<float>(p, file.swap)));
        break;
      case Scalar::kF64:
        values.push_back(static_cast<T>(load<double>(p, file.swap)));
        break;
      case Scalar::kI8:
        values.push_back(static_cast<T>(load<std::int8_t>(p, file.swap)));
        break;
      case Scalar::kU8:
        values.push_back(static_cast<T>(load<std::uint8_t>(p, file.swap)));
        break;
      case Scalar::kI16:
        values.push_back(static_cast<T>(load<std::int16_t>(p, file.swap)));
        break;
      case Scalar::kU16:
        values.push_back(static_cast<T>(load<std::uint16_t>(p, file.swap)));
        break;
      case Scalar::kI32:
        values.push_back(static_cast<T>(load<std::int32_t>(p, file.swap)));
        break;
      case Scalar::kU32:
        values.push_back(static_cast<T>(load<std::uint32_t>(p, file.swap)));
        break;
      case Scalar::kI64:
        values.push_back(static_cast<T>(load<std::int64_t>(p, file.swap)));
        break;
      case Scalar::kU64: {
        const auto v = load<std::uint64_t>(p, file.swap);
        // Larger than int64 can only be garbage here; keep it out of range rather than wrap.
        values.push_back(v > static_cast<std::uint64_t>(INT64_MAX) ? static_cast<T>(-1)
                                                                   : static_cast<T>(v));
        break;
      }
    }
  }
  return values;
}

std::int64_t count_attribute(Reader& r, const XmlTag& tag, std::string_view key) {
  const auto value = r.attribute(tag, key);
  std::int64_t n = 0;
  if (!value || !detail::parse_int(*value, n) || n < 0 || n > INT32_MAX) {
    r.fail(tag.begin, "<Piece> needs a valid " + std::string(key) + " attribute");
  }
  return n;
}

}  // namespace

LoadedMesh read_vtu(std::string_view content, std::string_view source_name) {
  Reader r(content, source_name);
  LoadedMesh out;
  out.report.format = "vtu";
  FileInfo file;
  bool have_root = false;
  bool closed_root = false;
  int pieces = 0;
  std::size_t piece_offset = 0;
  std::int64_t declared_points = 0;
  std::int64_t declared_cells = 0;
  enum class Section { kOther, kPoints, kCells } section = Section::kOther;
  std::optional<ArrayInfo> points, connectivity, offsets, types;

  while (auto tag = r.next_tag()) {
    if (!have_root) {
      if (tag->name != "VTKFile" || tag->closing)
        r.fail(tag->begin, "not a VTK XML file (root element must be <VTKFile>)");
      have_root = true;
      const std::string_view type = r.attribute(*tag, "type").value_or("");
      if (type != "UnstructuredGrid") {
        r.fail(tag->begin,
               "VTK XML type '" + std::string(type) + "' is not supported (need UnstructuredGrid)");
      }
      if (const auto compressor = r.attribute(*tag, "compressor");
          compressor && !compressor->empty()) {
        r.fail(tag->begin,
               "compressed VTK XML data (" + std::string(*compressor) + ") is not supported");
      }
      const std::string_view order = r.attribute(*tag, "byte_order").value_or("LittleEndian");
      if (order != "LittleEndian" && order != "BigEndian")
        r.fail(tag->begin, "unknown byte_order '" + std::string(order) + "'");
      file.swap = (order == "BigEndian") != (std::endian::native == std::endian::big);
      const std::string_view header = r.attribute(*tag, "header_type").value_or("UInt32");
      if (header == "UInt64") {
        file.header_size = 8;
      } else if (header != "UInt32") {
        r.fail(tag->begin, "unsupported header_type '" + std::string(header) + "'");
      }
      continue;
    }
    if (tag->name == "VTKFile" && tag->closing) {
      closed_root = true;
      break;
    }
    if (tag->name == "AppendedData") {
      // Raw bytes follow that must not be scanned as XML; appended arrays are rejected below.
      closed_root = true;
      break;
    }
    if (tag->name == "Piece" && !tag->closing) {
      if (++pieces > 1) r.fail(tag->begin, "files with more than one <Piece> are not supported");
      piece_offset = tag->begin;
      declared_points = count_attribute(r, *tag, "NumberOfPoints");
      declared_cells = count_attribute(r, *tag, "NumberOfCells");
    } else if (tag->name == "Points" || tag->name == "Cells") {
      const Section s = tag->name == "Points" ? Section::kPoints : Section::kCells;
      section = tag->closing ? Section::kOther : s;
    } else if (tag->name == "DataArray" && !tag->closing) {
      if (pieces == 0) r.fail(tag->begin, "DataArray outside a <Piece>");
      ArrayInfo a;
      a.tag = *tag;
      if (!tag->self_closing) {
        a.text = r.element_text(*tag, "</DataArray");
        a.text_offset = tag->end;
      }
      const std::string name(r.attribute(*tag, "Name").value_or(""));
      if (section == Section::kPoints && !points) {
        a.name = "Points";
        points = a;
      } else if (section == Section::kCells) {
        a.name = name;
        if (name == "connectivity") connectivity = a;
        if (name == "offsets") offsets = a;
        if (name == "types") types = a;
      }
    }
  }
  if (!have_root) r.fail(0, "not a VTK XML file (no <VTKFile> element)");
  if (pieces == 0) r.fail(content.size(), "no <Piece> in the file (truncated?)");
  if (!points) r.fail(piece_offset, "no Points DataArray in the <Piece>");
  if (!connectivity || !offsets || !types) {
    r.fail(piece_offset, "<Cells> needs connectivity, offsets and types DataArrays");
  }
  const std::int64_t components = [&] {
    std::int64_t c = 1;
    const auto v = r.attribute(points->tag, "NumberOfComponents");
    if (!v || !detail::parse_int(*v, c)) c = 1;
    return c;
  }();
  if (components != 3)
    r.fail(points->tag.begin, "Points DataArray must have NumberOfComponents=\"3\"");

  const auto xyz = decode<double>(r, file, *points);
  if (static_cast<std::int64_t>(xyz.size()) != 3 * declared_points) {
    r.fail(points->tag.begin, "Points DataArray has " + str(std::int64_t(xyz.size())) +
                                  " values but NumberOfPoints=" + str(declared_points) + " needs " +
                                  str(3 * declared_points) + " (wrong counts)");
  }
  out.mesh.points.reserve(static_cast<std::size_t>(declared_points));
  for (std::size_t i = 0; i < xyz.size(); i += 3) {
    const Eigen::Vector3d p(xyz[i], xyz[i + 1], xyz[i + 2]);
    if (!p.allFinite())
      r.fail(points->tag.begin, "point " + str(std::int64_t(i / 3)) + ": NaN/Inf coordinate");
    out.mesh.points.push_back(p);
  }

  const auto conn = decode<std::int64_t>(r, file, *connectivity);
  const auto offs = decode<std::int64_t>(r, file, *offsets);
  const auto cell_types = decode<std::int64_t>(r, file, *types);
  for (const auto* a : {&offs, &cell_types}) {
    if (static_cast<std::int64_t>(a->size()) != declared_cells) {
      const ArrayInfo& info = a == &offs ? *offsets : *types;
      r.fail(info.tag.begin, "DataArray '" + info.name + "' has " + str(std::int64_t(a->size())) +
                                 " values but NumberOfCells=" + str(declared_cells) +
                                 " (wrong counts)");
    }
  }
  std::int64_t begin = 0;
  for (std::size_t c = 0; c < offs.size(); ++c) {
    const std::int64_t end = offs[c];
    if (end < begin || end > static_cast<std::int64_t>(conn.size())) {
      r.fail(offsets->tag.begin, "cell " + str(std::int64_t(c)) + ": offset " + str(end) +
                                     " is outside the connectivity array of " +
                                     str(std::int64_t(conn.size())) +
                                     " values (wrong counts or truncated connectivity)");
    }
    const std::int64_t size = end - begin;
    const std::int64_t type = cell_types[c];
    if (type == detail::kVtkTetra || type == detail::kVtkTriangle) {
      const std::int64_t expected = type == detail::kVtkTetra ? 4 : 3;
      if (size != expected) {
        r.fail(offsets->tag.begin, "cell " + str(std::int64_t(c)) + ": type " + str(type) +
                                       " needs " + str(expected) + " points, has " + str(size));
      }
      std::array<Index, 4> ids{};
      for (std::int64_t k = 0; k < expected; ++k) {
        const std::int64_t id = conn[static_cast<std::size_t>(begin + k)];
        if (id < 0 || id >= declared_points) {
          r.fail(connectivity->tag.begin, "cell " + str(std::int64_t(c)) + ": point index " +
                                              str(id) + " out of range (" + str(declared_points) +
                                              " points)");
        }
        ids[static_cast<std::size_t>(k)] = static_cast<Index>(id);
      }
      if (expected == 4) {
        out.mesh.tets.push_back(ids);
      } else {
        out.mesh.given_triangles.push_back({ids[0], ids[1], ids[2]});
      }
    } else {
      ++out.report.dropped_non_tet_elements;
    }
    begin = end;
  }
  if (begin != static_cast<std::int64_t>(conn.size())) {
    r.fail(connectivity->tag.begin, "connectivity has " + str(std::int64_t(conn.size())) +
                                        " values but the offsets use " + str(begin) +
                                        " (wrong counts)");
  }
  if (!closed_root) r.fail(content.size(), "file ends before </VTKFile> (truncated file?)");
  return out;
}

}  // namespace hvss::mesh
