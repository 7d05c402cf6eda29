#include "common/mesh/vtu_reader.h"

#include "common/mesh/base64.h"
#include "common/mesh/mesh_error.h"
#include "common/mesh/text_cursor.h"
#include "common/mesh/vtk_cell_types.h"

#include <pugixml.hpp>

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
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

// What error messages need: the source name and the original text, whose byte offsets (pugixml's
// parse error offset, xml_node::offset_debug) become line numbers.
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

  // offset_debug() is the offset of the element's name (same line as its '<'); it is -1 only for
  // nodes not taken from the buffer, which a freshly parsed document does not have.
  [[noreturn]] void fail(const pugi::xml_node& node, std::string_view message) const {
    const std::ptrdiff_t offset = node.offset_debug();
    if (offset < 0) throw MeshError(std::string(source_) + ": " + std::string(message));
    fail(static_cast<std::size_t>(offset), message);
  }

  std::optional<std::string_view> attribute(const pugi::xml_node& node, const char* key) const {
    const pugi::xml_attribute a = node.attribute(key);
    if (!a) return std::nullopt;
    return std::string_view(a.value());
  }

  std::string_view source() const { return source_; }
  std::string_view text() const { return text_; }

 private:
  std::string_view text_;
  std::string_view source_;
};

// The element still open where parsing stopped: the deepest one of the partly parsed tree whose
// end tag is not in `parsed` (the text up to that point). VTK files do not nest elements of the
// same name, so the first "</Name>" after an element's start is its own end tag. They nest six
// deep at most; the walk stops at kMaxDepth so that a deeply nested hostile file costs no more
// than that many scans of its text.
pugi::xml_node innermost_unclosed(const pugi::xml_document& doc, std::string_view parsed) {
  constexpr int kMaxDepth = 16;
  pugi::xml_node open;
  int depth = 0;
  for (pugi::xml_node n = doc.document_element(); n && depth < kMaxDepth; n = n.last_child()) {
    if (n.type() != pugi::node_element) break;
    ++depth;
    const std::ptrdiff_t at = n.offset_debug();
    const std::string end_tag = std::string("</") + n.name();
    std::size_t p = at < 0 ? std::string_view::npos : parsed.find(end_tag, std::size_t(at));
    while (p != std::string_view::npos) {
      const std::size_t after = parsed.find_first_not_of(" \t\r\n", p + end_tag.size());
      if (after != std::string_view::npos && parsed[after] == '>') break;
      p = parsed.find(end_tag, p + 1);
    }
    if (p != std::string_view::npos) break;
    open = n;
  }
  return open;
}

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
  pugi::xml_node node;
};

// The character data of a DataArray: one PCDATA node unless comments or CDATA sections split it,
// then the pieces joined (their line numbers then count from the first piece). Child elements
// such as VTK's <InformationKey> are not data.
std::string_view array_text(const pugi::xml_node& node, std::string& joined, std::size_t& offset) {
  std::string_view first;
  int pieces = 0;
  offset = static_cast<std::size_t>(std::max<std::ptrdiff_t>(node.offset_debug(), 0));
  for (const pugi::xml_node& child : node.children()) {
    if (child.type() != pugi::node_pcdata && child.type() != pugi::node_cdata) continue;
    if (pieces++ == 0) {
      first = child.value();
      offset = static_cast<std::size_t>(std::max<std::ptrdiff_t>(child.offset_debug(), 0));
    } else {
      if (pieces == 2) joined = first;
      joined += child.value();
    }
  }
  return pieces > 1 ? std::string_view(joined) : first;
}

struct FileInfo {
  bool swap = false;            // file byte order differs from ours
  std::size_t header_size = 4;  // UInt32 or UInt64 size header of binary arrays
};

// Decodes a DataArray into doubles (points) or int64 (cells): one template for both keeps the
// ASCII and binary paths identical for every element type.
template <class T>
std::vector<T> decode(const Reader& r, const FileInfo& file, const ArrayInfo& a) {
  const std::string_view type_name = r.attribute(a.node, "type").value_or("");
  const auto type = scalar_type(type_name);
  if (!type) {
    r.fail(a.node, "DataArray '" + a.name + "': unsupported type '" + std::string(type_name) + "'");
  }
  if (std::is_integral_v<T> && (*type == Scalar::kF32 || *type == Scalar::kF64)) {
    r.fail(a.node,
           "DataArray '" + a.name + "' must have an integer type, not " + std::string(type_name));
  }
  const std::string_view format = r.attribute(a.node, "format").value_or("ascii");
  std::string joined;
  std::size_t text_offset = 0;
  const std::string_view text = array_text(a.node, joined, text_offset);
  std::vector<T> values;
  if (format == "ascii") {
    TextCursor cur(text, r.source(), r.line_at(text_offset));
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
    r.fail(a.node, "DataArray '" + a.name +
                       "' uses appended data (format=\"appended\"), which is not supported; "
                       "save the file with ascii or inline binary DataArrays");
  }
  if (format != "binary") {
    r.fail(a.node, "DataArray '" + a.name + "': unknown format '" + std::string(format) + "'");
  }
  const auto bytes = detail::decode_base64(text);
  if (!bytes) r.fail(text_offset, "DataArray '" + a.name + "': invalid base64 data");
  if (bytes->size() < file.header_size) {
    r.fail(text_offset,
           "DataArray '" + a.name + "': binary data shorter than its size header (truncated?)");
  }
  const std::uint64_t payload = file.header_size == 4
                                    ? load<std::uint32_t>(bytes->data(), file.swap)
                                    : load<std::uint64_t>(bytes->data(), file.swap);
  const std::size_t size = scalar_size(*type);
  if (payload > bytes->size() - file.header_size) {
    r.fail(text_offset, "DataArray '" + a.name + "': header announces " +
                            str(std::int64_t(payload)) + " bytes but only " +
                            str(std::int64_t(bytes->size() - file.header_size)) +
                            " follow (truncated?)");
  }
  if (payload % size != 0) {
    r.fail(text_offset, "DataArray '" + a.name + "': " + str(std::int64_t(payload)) +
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

std::int64_t count_attribute(const Reader& r, const pugi::xml_node& piece, const char* key) {
  const auto value = r.attribute(piece, key);
  std::int64_t n = 0;
  if (!value || !detail::parse_int(*value, n) || n < 0 || n > INT32_MAX) {
    r.fail(piece, "<Piece> needs a valid " + std::string(key) + " attribute");
  }
  return n;
}

// The <VTKFile> attributes this reader depends on.
FileInfo check_root(const Reader& r, const pugi::xml_node& root) {
  if (std::string_view(root.name()) != "VTKFile")
    r.fail(root, "not a VTK XML file (root element must be <VTKFile>)");
  const std::string_view type = r.attribute(root, "type").value_or("");
  if (type != "UnstructuredGrid") {
    r.fail(root,
           "VTK XML type '" + std::string(type) + "' is not supported (need UnstructuredGrid)");
  }
  if (const auto compressor = r.attribute(root, "compressor"); compressor && !compressor->empty())
    r.fail(root, "compressed VTK XML data (" + std::string(*compressor) + ") is not supported");
  FileInfo file;
  const std::string_view order = r.attribute(root, "byte_order").value_or("LittleEndian");
  if (order != "LittleEndian" && order != "BigEndian")
    r.fail(root, "unknown byte_order '" + std::string(order) + "'");
  file.swap = (order == "BigEndian") != (std::endian::native == std::endian::big);
  const std::string_view header = r.attribute(root, "header_type").value_or("UInt32");
  if (header == "UInt64") {
    file.header_size = 8;
  } else if (header != "UInt32") {
    r.fail(root, "unsupported header_type '" + std::string(header) + "'");
  }
  return file;
}

// Parses the XML into doc and returns the checked <VTKFile> attributes; throws MeshError with the
// line of a syntax error, or the element a truncated file ends inside.
FileInfo parse_document(const Reader& r, pugi::xml_document& doc) {
  const std::string_view text = r.text();
  // <AppendedData> holds raw bytes, which are not XML; the reader rejects appended arrays anyway,
  // so only the part before it is parsed, and that part ends with elements left open.
  std::size_t xml_size = text.size();
  const std::size_t appended = text.find("<AppendedData");
  if (appended != std::string_view::npos) xml_size = appended;
  const pugi::xml_parse_result result =
      doc.load_buffer(text.data(), xml_size, pugi::parse_default, pugi::encoding_utf8);
  const bool open_at_cut = appended != std::string_view::npos &&
                           result.status == pugi::status_end_element_mismatch &&
                           static_cast<std::size_t>(result.offset) + 1 >= xml_size;
  const pugi::xml_node root = doc.document_element();
  // The root's start tag is complete when the parser went past it; its attributes are then
  // checked first, as a wrong kind of file says more than where that file is broken.
  const bool root_read =
      root && (result || result.status == pugi::status_end_element_mismatch || root.first_child());
  if (!result && !open_at_cut) {
    if (result.status == pugi::status_out_of_memory) {
      throw MeshError(std::string(r.source()) + ": out of memory while parsing the XML");
    }
    if (root_read) (void)check_root(r, root);
    const auto offset = static_cast<std::size_t>(std::max<std::ptrdiff_t>(result.offset, 0));
    // pugixml reports the end of the text (its last byte) for a file cut short.
    if (offset + 1 >= xml_size) {
      const pugi::xml_node open = innermost_unclosed(doc, text.substr(0, xml_size));
      if (!open || open == root) r.fail(offset, "file ends before </VTKFile> (truncated file?)");
      r.fail(open, "file ends before </VTKFile>: <" + std::string(open.name()) +
                       "> is not closed (truncated file?)");
    }
    if (result.status == pugi::status_end_element_mismatch) {
      // The offset is that of the end tag's name.
      const std::string_view rest = text.substr(offset);
      const std::string end_tag(rest.substr(0, rest.find_first_of(" \t\r\n>")));
      const pugi::xml_node open = innermost_unclosed(doc, text.substr(0, offset));
      if (open) {
        r.fail(offset, "end tag </" + end_tag + "> does not match <" + open.name() + "> at line " +
                           std::to_string(r.line_at(std::size_t(open.offset_debug()))));
      }
      r.fail(offset, "end tag </" + end_tag + "> has no matching start tag");
    }
    std::string why = result.description();
    if (!why.empty()) why[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(why[0])));
    r.fail(offset, "malformed XML: " + why);
  }
  if (!root) r.fail(0, "not a VTK XML file (no <VTKFile> element)");
  return check_root(r, root);
}

}  // namespace

LoadedMesh read_vtu(std::string_view content, std::string_view source_name) {
  const Reader r(content, source_name);
  pugi::xml_document doc;
  const FileInfo file = parse_document(r, doc);
  LoadedMesh out;
  out.report.format = "vtu";
  const pugi::xml_node root = doc.document_element();
  const pugi::xml_node grid = root.child("UnstructuredGrid");
  if (!grid) r.fail(root, "no <UnstructuredGrid> in <VTKFile>");
  const pugi::xml_node piece = grid.child("Piece");
  if (!piece) r.fail(grid, "no <Piece> in <UnstructuredGrid>");
  if (const pugi::xml_node second = piece.next_sibling("Piece"))
    r.fail(second, "files with more than one <Piece> are not supported");
  const std::int64_t declared_points = count_attribute(r, piece, "NumberOfPoints");
  const std::int64_t declared_cells = count_attribute(r, piece, "NumberOfCells");

  const pugi::xml_node points_node = piece.child("Points").child("DataArray");
  if (!points_node) r.fail(piece, "no Points DataArray in the <Piece>");
  const ArrayInfo points{"Points", points_node};
  const pugi::xml_node cells = piece.child("Cells");
  const auto cell_array = [&](const char* name) -> std::optional<ArrayInfo> {
    const pugi::xml_node n = cells.find_child_by_attribute("DataArray", "Name", name);
    if (!n) return std::nullopt;
    return ArrayInfo{name, n};
  };
  const auto connectivity = cell_array("connectivity");
  const auto offsets = cell_array("offsets");
  const auto types = cell_array("types");
  if (!connectivity || !offsets || !types) {
    r.fail(cells ? cells : piece, "<Cells> needs connectivity, offsets and types DataArrays");
  }
  const std::int64_t components = [&] {
    std::int64_t c = 1;
    const auto v = r.attribute(points.node, "NumberOfComponents");
    if (!v || !detail::parse_int(*v, c)) c = 1;
    return c;
  }();
  if (components != 3) r.fail(points.node, "Points DataArray must have NumberOfComponents=\"3\"");

  const auto xyz = decode<double>(r, file, points);
  if (static_cast<std::int64_t>(xyz.size()) != 3 * declared_points) {
    r.fail(points.node, "Points DataArray has " + str(std::int64_t(xyz.size())) +
                            " values but NumberOfPoints=" + str(declared_points) + " needs " +
                            str(3 * declared_points) + " (wrong counts)");
  }
  out.mesh.points.reserve(static_cast<std::size_t>(declared_points));
  for (std::size_t i = 0; i < xyz.size(); i += 3) {
    const Eigen::Vector3d p(xyz[i], xyz[i + 1], xyz[i + 2]);
    if (!p.allFinite())
      r.fail(points.node, "point " + str(std::int64_t(i / 3)) + ": NaN/Inf coordinate");
    out.mesh.points.push_back(p);
  }

  const auto conn = decode<std::int64_t>(r, file, *connectivity);
  const auto offs = decode<std::int64_t>(r, file, *offsets);
  const auto cell_types = decode<std::int64_t>(r, file, *types);
  for (const auto* a : {&offs, &cell_types}) {
    if (static_cast<std::int64_t>(a->size()) != declared_cells) {
      const ArrayInfo& info = a == &offs ? *offsets : *types;
      r.fail(info.node, "DataArray '" + info.name + "' has " + str(std::int64_t(a->size())) +
                            " values but NumberOfCells=" + str(declared_cells) + " (wrong counts)");
    }
  }
  std::int64_t begin = 0;
  for (std::size_t c = 0; c < offs.size(); ++c) {
    const std::int64_t end = offs[c];
    if (end < begin || end > static_cast<std::int64_t>(conn.size())) {
      r.fail(offsets->node, "cell " + str(std::int64_t(c)) + ": offset " + str(end) +
                                " is outside the connectivity array of " +
                                str(std::int64_t(conn.size())) +
                                " values (wrong counts or truncated connectivity)");
    }
    const std::int64_t size = end - begin;
    const std::int64_t type = cell_types[c];
    if (type == detail::kVtkTetra || type == detail::kVtkTriangle) {
      const std::int64_t expected = type == detail::kVtkTetra ? 4 : 3;
      if (size != expected) {
        r.fail(offsets->node, "cell " + str(std::int64_t(c)) + ": type " + str(type) + " needs " +
                                  str(expected) + " points, has " + str(size));
      }
      std::array<Index, 4> ids{};
      for (std::int64_t k = 0; k < expected; ++k) {
        const std::int64_t id = conn[static_cast<std::size_t>(begin + k)];
        if (id < 0 || id >= declared_points) {
          r.fail(connectivity->node, "cell " + str(std::int64_t(c)) + ": point index " + str(id) +
                                         " out of range (" + str(declared_points) + " points)");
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
    r.fail(connectivity->node, "connectivity has " + str(std::int64_t(conn.size())) +
                                   " values but the offsets use " + str(begin) + " (wrong counts)");
  }
  return out;
}

}  // namespace hvss::mesh
