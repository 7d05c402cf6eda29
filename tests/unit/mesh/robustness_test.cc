// Damaged input must end in a MeshError (or a valid mesh), never a crash or another exception.
// A cheap stand-in for the fuzzers that will drive parse_mesh later.

#include "common/mesh/mesh_error.h"
#include "common/mesh/mesh_loader.h"
#include "common/mesh/mesh_writer.h"
#include "tests/unit/mesh/test_meshes.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

namespace hvss::mesh {
namespace {

// Returns false if anything but MeshError escaped.
bool survives(const std::string& content, const std::string& name) {
  try {
    (void)parse_mesh(content, name);
  } catch (const MeshError&) {
  } catch (const std::exception& e) {
    ADD_FAILURE() << name << ": non-MeshError exception: " << e.what();
    return false;
  }
  return true;
}

std::vector<std::pair<std::string, std::string>> samples() {
  TetMesh grid = testing::kuhn_grid(2);
  grid.given_triangles = {{0, 1, 3}};
  return {
      {"grid.msh", format_msh41(grid)},
      {"v2.msh",
       "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n4\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n"
       "$EndNodes\n$Elements\n2\n1 4 2 0 1 1 2 3 4\n2 1 2 0 1 1 2\n$EndElements\n"},
      {"v1.msh",
       "$NOD\n4\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n$ENDNOD\n$ELM\n1\n1 4 1 1 4 1 2 3 4\n"
       "$ENDELM\n"},
      {"legacy.vtk",
       "# vtk DataFile Version 3.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 4 float\n"
       "0 0 0 1 0 0 0 1 0 0 0 1\nCELLS 1 5\n4 0 1 2 3\nCELL_TYPES 1\n10\n"},
      {"x.vtu",
       "<VTKFile type=\"UnstructuredGrid\" header_type=\"UInt32\"><UnstructuredGrid>"
       "<Piece NumberOfPoints=\"4\" NumberOfCells=\"1\"><Points><DataArray type=\"Float32\" "
       "NumberOfComponents=\"3\" format=\"ascii\">0 0 0 1 0 0 0 1 0 0 0 1</DataArray></Points>"
       "<Cells><DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">0 1 2 3"
       "</DataArray><DataArray type=\"Int32\" Name=\"offsets\" format=\"binary\">BAAAAAQAAAA="
       "</DataArray><DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">10</DataArray>"
       "</Cells></Piece></UnstructuredGrid></VTKFile>\n"},
  };
}

TEST(MeshRobustness, SamplesAreValid) {
  for (const auto& [name, text] : samples()) EXPECT_NO_THROW((void)parse_mesh(text, name)) << name;
}

TEST(MeshRobustness, EveryTruncationFailsCleanly) {
  for (const auto& [name, text] : samples()) {
    for (std::size_t n = 0; n < text.size(); ++n) {
      if (!survives(text.substr(0, n), name)) return;
    }
  }
}

TEST(MeshRobustness, RandomCorruptionFailsCleanly) {
  std::mt19937 rng(12345);
  const std::string junk = "0123456789-+.eE $\n<>\"=/ainfNA#";
  for (const auto& [name, text] : samples()) {
    for (int round = 0; round < 2000; ++round) {
      std::string bad = text;
      const int edits = 1 + static_cast<int>(rng() % 4);
      for (int e = 0; e < edits; ++e) {
        const std::size_t at = rng() % bad.size();
        switch (rng() % 3) {
          case 0:
            bad[at] = junk[rng() % junk.size()];
            break;
          case 1:
            bad.erase(at, 1 + rng() % 8);
            break;
          default:
            bad.insert(at, 1, junk[rng() % junk.size()]);
        }
        if (bad.empty()) bad.push_back(' ');
      }
      if (!survives(bad, name)) return;
    }
  }
}

TEST(MeshRobustness, TruncatedSofaFilesFailCleanly) {
  const auto dir = std::filesystem::path(HVSS_SHARED_DIR) / "meshes" / "sofa";
  if (!std::filesystem::is_directory(dir)) GTEST_SKIP() << "no SOFA meshes in " << dir;
  for (const char* file : {"liver2.msh", "cube_low_res.msh", "Bunny.vtk"}) {
    std::ifstream is(dir / file, std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(is)), std::istreambuf_iterator<char>());
    for (int k = 1; k < 40; ++k) {
      if (!survives(text.substr(0, text.size() * k / 40), file)) return;
    }
  }
}

}  // namespace
}  // namespace hvss::mesh
