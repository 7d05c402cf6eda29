#include "common/mesh/mesh_error.h"
#include "common/mesh/mesh_loader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace hvss::mesh {
namespace {

using ::testing::HasSubstr;

void expect_error(const std::string& content, std::initializer_list<const char*> fragments,
                  const char* name) {
  try {
    (void)parse_mesh(content, name);
    ADD_FAILURE() << "no MeshError for:\n" << content;
  } catch (const MeshError& e) {
    for (const char* f : fragments) EXPECT_THAT(e.what(), HasSubstr(f));
  }
}

// ---- legacy VTK ----

const std::string kLegacyHead =
    "# vtk DataFile Version 3.0\nhand-written two tets\nASCII\nDATASET UNSTRUCTURED_GRID\n"
    "POINTS 6 double\n0 0 0  1 0 0  0 1 0\n0 0 1\n0 0 -1\n5 5 5\n";

TEST(MeshVtkLegacy, ReadsClassicCellsAndDropsOthers) {
  const std::string text = kLegacyHead +
                           "CELLS 4 17\n4 0 1 2 3\n4 0 2 1 4\n3 0 1 3\n2 0 1\n"
                           "CELL_TYPES 4\n10\n10\n5\n3\n"
                           "CELL_DATA 4\nSCALARS m int 1\nLOOKUP_TABLE default\n1 1 1 1\n";
  const LoadedMesh m = parse_mesh(text, "two.vtk");
  EXPECT_EQ(m.report.format, "vtk");
  EXPECT_EQ(m.mesh.tets.size(), 2u);
  EXPECT_EQ(m.mesh.given_triangles.size(), 1u);
  EXPECT_EQ(m.report.dropped_non_tet_elements, 1);
  // Point 5 (5,5,5) is used by no tet.
  EXPECT_EQ(m.report.dropped_points, 1);
  EXPECT_EQ(m.mesh.points.size(), 5u);
}

TEST(MeshVtkLegacy, ReadsVersion51OffsetsLayout) {
  const std::string text =
      "# vtk DataFile Version 5.1\nnew layout\nASCII\nDATASET UNSTRUCTURED_GRID\n"
      "POINTS 5 float\n0 0 0 1 0 0 0 1 0 0 0 1 0 0 -1\n"
      "METADATA\nINFORMATION 0\n\n"
      "CELLS 3 8\nOFFSETS vtktypeint64\n0 4 8\nCONNECTIVITY vtktypeint64\n0 1 2 3 0 2 1 4\n"
      "CELL_TYPES 2\n10 10\n";
  const LoadedMesh m = parse_mesh(text, "new.vtk");
  ASSERT_EQ(m.mesh.tets.size(), 2u);
  EXPECT_EQ(m.mesh.tets[1], (Tet{0, 2, 1, 4}));
  EXPECT_EQ(m.report.reoriented_tets, 0);
}

TEST(MeshVtkLegacy, Errors) {
  const std::string cells_ok = "CELLS 1 5\n4 0 1 2 3\n";
  expect_error(kLegacyHead + "CELLS 1 5\n4 0 1 2 9\nCELL_TYPES 1\n10\n",
               {"bad.vtk:10:", "cell 0: point index 9 out of range (6 points)"}, "bad.vtk");
  expect_error(kLegacyHead + cells_ok + "CELL_TYPES 2\n10 10\n",
               {"CELL_TYPES lists 2 types for 1 cells"}, "bad.vtk");
  expect_error(kLegacyHead + "CELLS 1 4\n3 0 1 2\nCELL_TYPES 1\n10\n",
               {"cell 0: type 10 needs 4 points, has 3"}, "bad.vtk");
  expect_error(kLegacyHead + "CELLS 1 6\n4 0 1 2 3\nCELL_TYPES 1\n10\n",
               {"declares a list size of 6", "wrong counts"}, "bad.vtk");
  expect_error(kLegacyHead + cells_ok, {"no CELL_TYPES section"}, "bad.vtk");
  expect_error(
      "# vtk DataFile Version 3.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 4 "
      "float\n0 0 0 1 0",
      {"bad.vtk:6:", "unexpected end of file", "truncated"}, "bad.vtk");
  expect_error(
      "# vtk DataFile Version 3.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 1 "
      "float\n0 NaN 0\n",
      {"bad.vtk:6:", "point 0: NaN/Inf coordinate"}, "bad.vtk");
  expect_error("# vtk DataFile Version 3.0\nt\nBINARY\nDATASET UNSTRUCTURED_GRID\n",
               {"bad.vtk:3:", "binary legacy VTK files are not supported"}, "bad.vtk");
  expect_error("# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\n",
               {"unsupported VTK dataset 'POLYDATA'"}, "bad.vtk");
}

// ---- VTK XML ----

std::string vtu(const std::string& points, const std::string& conn, const std::string& offsets,
                const std::string& types, const std::string& root_attrs = "",
                std::int64_t n_points = 5, std::int64_t n_cells = 3) {
  return "<?xml version=\"1.0\"?>\n<!-- written by hand -->\n"
         "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\"" +
         root_attrs + ">\n<UnstructuredGrid>\n<Piece NumberOfPoints=\"" + std::to_string(n_points) +
         "\" NumberOfCells=\"" + std::to_string(n_cells) +
         "\">\n<PointData></PointData>\n<Points>\n" + points + "</Points>\n<Cells>\n" + conn +
         offsets + types + "</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
}

std::string ascii_array(const char* type, const char* name, const std::string& values,
                        int components = 1) {
  return std::string("<DataArray type=\"") + type + "\" Name=\"" + name +
         "\" NumberOfComponents=\"" + std::to_string(components) + "\" format=\"ascii\">\n" +
         values + "\n</DataArray>\n";
}

const std::string kPoints = ascii_array("Float32", "Points", "0 0 0 1 0 0 0 1 0 0 0 1 0 0 -1", 3);
const std::string kConn = ascii_array("Int32", "connectivity", "0 1 2 3 0 2 1 4 0 1 3");
const std::string kOffsets = ascii_array("Int32", "offsets", "4 8 11");
const std::string kTypes = ascii_array("UInt8", "types", "10 10 5");

TEST(MeshVtu, ReadsAsciiAndDispatchesOnContentNotName) {
  // Named .vtk like SOFA's Bunny.vtk: the XML content decides.
  const LoadedMesh m = parse_mesh(vtu(kPoints, kConn, kOffsets, kTypes), "bunny_like.vtk");
  EXPECT_EQ(m.report.format, "vtu");
  EXPECT_EQ(m.mesh.points.size(), 5u);
  ASSERT_EQ(m.mesh.tets.size(), 2u);
  EXPECT_EQ(m.mesh.given_triangles.size(), 1u);
  EXPECT_EQ(m.mesh.tets[0], (Tet{0, 1, 2, 3}));
}

// Base64 of a VTK inline binary block: size header then payload, in the given byte order.
template <class T>
std::string binary_array(const char* type, const char* name, const std::vector<T>& values,
                         bool big_endian, bool header64, int components = 1) {
  std::vector<std::uint8_t> bytes;
  auto put = [&](const void* p, std::size_t n) {
    const auto* b = static_cast<const std::uint8_t*>(p);
    const bool swap = big_endian != (std::endian::native == std::endian::big);
    for (std::size_t i = 0; i < n; ++i) bytes.push_back(b[swap ? n - 1 - i : i]);
  };
  const std::uint64_t size = values.size() * sizeof(T);
  if (header64) {
    put(&size, 8);
  } else {
    const auto s32 = static_cast<std::uint32_t>(size);
    put(&s32, 4);
  }
  for (const T& v : values) put(&v, sizeof(T));
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string b64;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t g = (bytes[i] << 16) | ((i + 1 < bytes.size() ? bytes[i + 1] : 0) << 8) |
                            (i + 2 < bytes.size() ? bytes[i + 2] : 0);
    b64 += kAlphabet[(g >> 18) & 63];
    b64 += kAlphabet[(g >> 12) & 63];
    b64 += i + 1 < bytes.size() ? kAlphabet[(g >> 6) & 63] : '=';
    b64 += i + 2 < bytes.size() ? kAlphabet[g & 63] : '=';
  }
  return std::string("<DataArray type=\"") + type + "\" Name=\"" + name +
         "\" NumberOfComponents=\"" + std::to_string(components) + "\" format=\"binary\">\n  " +
         b64 + "\n</DataArray>\n";
}

class MeshVtuBinary : public ::testing::TestWithParam<std::tuple<bool, bool>> {};

TEST_P(MeshVtuBinary, DecodesInlineBase64) {
  const auto [big, header64] = GetParam();
  const std::vector<double> xyz = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0.1, 0.2, -1};
  const std::string attrs = std::string(" byte_order=\"") + (big ? "BigEndian" : "LittleEndian") +
                            "\" header_type=\"" + (header64 ? "UInt64" : "UInt32") + "\"";
  const std::string text =
      vtu(binary_array<double>("Float64", "Points", xyz, big, header64, 3),
          binary_array<std::int64_t>("Int64", "connectivity", {0, 1, 2, 3, 0, 2, 1, 4, 0, 1, 3},
                                     big, header64),
          binary_array<std::int32_t>("Int32", "offsets", {4, 8, 11}, big, header64),
          binary_array<std::uint8_t>("UInt8", "types", {10, 10, 5}, big, header64), attrs);
  const LoadedMesh m = parse_mesh(text, "bin.vtu");
  ASSERT_EQ(m.mesh.points.size(), 5u);
  EXPECT_EQ(m.mesh.points[4], Eigen::Vector3d(0.1, 0.2, -1));
  ASSERT_EQ(m.mesh.tets.size(), 2u);
  EXPECT_EQ(m.mesh.tets[1], (Tet{0, 2, 1, 4}));
  EXPECT_EQ(m.mesh.given_triangles.size(), 1u);
}

INSTANTIATE_TEST_SUITE_P(ByteOrderAndHeader, MeshVtuBinary,
                         ::testing::Combine(::testing::Bool(), ::testing::Bool()),
                         [](const auto& info) {  // e.g. BigEndian_UInt64Header
                           return std::string(std::get<0>(info.param) ? "BigEndian"
                                                                      : "LittleEndian") +
                                  (std::get<1>(info.param) ? "_UInt64Header" : "_UInt32Header");
                         });

TEST(MeshVtu, Errors) {
  // Wrong point count (what SOFA's broken Armadillo does).
  expect_error(
      vtu(kPoints, kConn, kOffsets, kTypes, "", 4),
      {"bad.vtu:", "Points DataArray has 15 values but NumberOfPoints=4 needs 12", "wrong counts"},
      "bad.vtu");
  // Connectivity shorter than the offsets claim.
  expect_error(
      vtu(kPoints, ascii_array("Int32", "connectivity", "0 1 2 3 0 2 1 4 0"), kOffsets, kTypes),
      {"cell 2: offset 11 is outside the connectivity array of 9 values"}, "bad.vtu");
  expect_error(
      vtu(kPoints, ascii_array("Int32", "connectivity", "0 1 2 3 0 2 1 7 0 1 3"), kOffsets, kTypes),
      {"cell 1: point index 7 out of range (5 points)"}, "bad.vtu");
  expect_error(vtu(kPoints, kConn, kOffsets, ascii_array("UInt8", "types", "10 10")),
               {"'types' has 2 values but NumberOfCells=3"}, "bad.vtu");
  expect_error(vtu(ascii_array("Float32", "Points", "0 0 0 1 0 0 0 1 0 0 0 1 0 0 oops", 3), kConn,
                   kOffsets, kTypes),
               {"bad.vtu:9:", "bad number 'oops'"}, "bad.vtu");
  expect_error(vtu(ascii_array("Float32", "Points", "0 0 0 1 0 0 0 1 0 0 0 1 0 0 inf", 3), kConn,
                   kOffsets, kTypes),
               {"point 4: NaN/Inf coordinate"}, "bad.vtu");
  // Unsupported encodings say so.
  std::string appended = kConn;
  appended.replace(appended.find("ascii"), 5, "appended");
  expect_error(vtu(kPoints, appended, kOffsets, kTypes),
               {"'connectivity' uses appended data", "not supported"}, "bad.vtu");
  expect_error(vtu(kPoints, kConn, kOffsets, kTypes, " compressor=\"vtkZLibDataCompressor\""),
               {"compressed VTK XML data (vtkZLibDataCompressor) is not supported"}, "bad.vtu");
  std::string bad64 = binary_array<std::int32_t>("Int32", "offsets", {4, 8, 11}, false, false);
  bad64[bad64.find(">\n  ") + 5] = '*';  // second base64 character
  expect_error(vtu(kPoints, kConn, bad64, kTypes), {"'offsets': invalid base64 data"}, "bad.vtu");
  // Truncated file.
  const std::string whole = vtu(kPoints, kConn, kOffsets, kTypes);
  expect_error(whole.substr(0, whole.find("</Cells>")), {"before </VTKFile>", "truncated"},
               "bad.vtu");
  expect_error(whole.substr(0, whole.find("4 8 11")), {"not closed (truncated file?)"}, "bad.vtu");
  // Malformed XML: the line of the bad end tag and the element it should close.
  std::string mismatch = whole;
  mismatch.replace(mismatch.find("</Points>"), 9, "</Pointz>");
  expect_error(mismatch, {"bad.vtu:11:", "end tag </Pointz> does not match <Points> at line 7"},
               "bad.vtu");
  expect_error("<VTKFile type=\"PolyData\">", {"type 'PolyData' is not supported"}, "bad.vtu");
}

TEST(MeshLoader, UnknownFormatAndEmptyFile) {
  expect_error("hello world\n", {"weird.dat: unknown mesh format", "starts with 'hello world'"},
               "weird.dat");
  expect_error("   \n", {"weird.dat: empty file"}, "weird.dat");
  expect_error("<html></html>", {"unknown mesh format"}, "weird.dat");
}

}  // namespace
}  // namespace hvss::mesh
