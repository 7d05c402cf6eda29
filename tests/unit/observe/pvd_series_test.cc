// PvdSeries (client/observe/pvd_series.h): every frame's .vtu reads back with its positions and
// cells, the .pvd lists each object of each frame with its time, and the displacement field is
// positions minus the rest shape.

#include "client/observe/pvd_series.h"
#include "common/mesh/vtu_reader.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

namespace hvss::observe {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

ObjectTopology tetra(const std::string& name) {
  ObjectTopology t;
  t.name = name;
  t.rest_positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  t.tets = {{0, 1, 2, 3}};
  t.surface = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  return t;
}

class Pvd : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("hvss_pvd_" + std::to_string(getpid()));
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(Pvd, FramesAndCollection) {
  const auto a = tetra("kidney"), b = tetra("tumour 2");  // a name that needs escaping in files
  PvdSeries series(dir_, PvdCells::kVolume);
  std::vector<double> pa = a.rest_positions, pb = b.rest_positions;
  for (int f = 0; f < 3; ++f) {
    pa[0] = 0.01 * f;
    const std::vector<FrameObject> frame{{&a, pa}, {&b, pb}};
    series.add_frame(0.5 * f, frame);
  }
  EXPECT_EQ(series.frames(), 3u);
  ASSERT_EQ(series.last_frame_files().size(), 2u);

  const std::string pvd = slurp(series.pvd_path());
  const std::regex entry(
      R"re(<DataSet timestep="([^"]+)" group="" part="(\d)" file="([^"]+)"/>)re");
  std::vector<std::smatch> entries;
  for (auto it = std::sregex_iterator(pvd.begin(), pvd.end(), entry); it != std::sregex_iterator();
       ++it) {
    entries.push_back(*it);
  }
  ASSERT_EQ(entries.size(), 6u) << pvd;
  EXPECT_EQ(entries[4][1], "1");
  EXPECT_EQ(entries[5][2], "1");
  EXPECT_EQ(entries[5][3].str().find(' '), std::string::npos);  // file names are plain
  const auto last = mesh::read_vtu(slurp(dir_ / entries[4][3].str()), "last");
  ASSERT_EQ(last.mesh.points.size(), 4u);
  EXPECT_EQ(last.mesh.points[0].x(), 0.02);
  EXPECT_EQ(last.mesh.tets.size(), 1u);
  EXPECT_TRUE(last.mesh.given_triangles.empty());
  // displacement = positions - rest: only point 0's x moved.
  const std::string text = slurp(dir_ / entries[4][3].str());
  EXPECT_NE(text.find("\n0.02 0 0\n0 0 0\n"), std::string::npos) << text;
}

TEST_F(Pvd, SurfaceCellsAndSizeCheck) {
  const auto a = tetra("kidney");
  PvdSeries series(dir_, PvdCells::kSurface);
  const std::vector<FrameObject> ok{{&a, a.rest_positions}};
  series.add_frame(0, ok);
  const auto m = mesh::read_vtu(slurp(series.last_frame_files()[0]), "s");
  EXPECT_TRUE(m.mesh.tets.empty());
  EXPECT_EQ(m.mesh.given_triangles.size(), 4u);
  const std::vector<double> wrong(6, 0.0);
  const std::vector<FrameObject> bad{{&a, wrong}};
  EXPECT_THROW(series.add_frame(1, bad), std::runtime_error);
}

}  // namespace
}  // namespace hvss::observe
