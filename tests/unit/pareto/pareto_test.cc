// The pieces of hvss-bench pareto / reference, each pinned cheaply: the front
// extraction, the reference series' file format and comparison, the scene variants, and the
// resampled meshes with the counts scenes/README.md states.

#include "bench/hvss_bench/pareto_front.h"
#include "bench/hvss_bench/reference.h"
#include "bench/hvss_bench/scene_variant.h"
#include "common/mesh/mesh_loader.h"
#include "common/scene/scene_error.h"
#include "common/scene/scene_loader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace hvss::bench {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

const std::string kSource = HVSS_SOURCE_DIR;

TEST(ParetoFront, SmallTable) {
  // (cost, error). Front by hand: a (1, 9), c (2, 4), e (5, 1); b is dominated by a (same cost,
  // more error), d by c, f by e (equal error, more cost), g is NaN.
  const std::vector<std::pair<double, double>> p{{1, 9}, {1, 10}, {2, 4},  {3, 4},
                                                 {5, 1}, {6, 1},  {NAN, 0}};
  EXPECT_THAT(pareto_front(p), ElementsAre(true, false, true, false, true, false, false));
}

TEST(ParetoFront, TiesAndOrderDoNotMatter) {
  const std::vector<std::pair<double, double>> p{{4, 1}, {2, 2}, {2, 2}, {1, 5}, {3, 3}};
  EXPECT_THAT(pareto_front(p), ElementsAre(true, true, true, true, false));
  EXPECT_TRUE(pareto_front(std::vector<std::pair<double, double>>{}).empty());
}

Series ramp(double dt, double end, double slope, double offset = 0) {
  Series s;
  for (double t = dt; t <= end + 1e-12; t += dt) {
    s.push_back({t, Eigen::Vector3d(0, 0, offset + slope * t), 1e-4 * t});
  }
  return s;
}

TEST(ReferenceCompare, InterpolatesAcrossRates) {
  // A linear force sampled at 1 kHz against the same line sampled at 250 Hz: linear
  // interpolation is exact, so the error is zero; an offset of 0.1 N is an error of 0.1 N.
  const Series reference = ramp(0.001, 1.0, 2.0);
  const SeriesError same = compare(ramp(0.004, 1.0, 2.0), reference);
  EXPECT_NEAR(same.force_rms_n, 0, 1e-12);
  EXPECT_NEAR(same.force_max_n, 0, 1e-12);
  EXPECT_NEAR(same.penetration_max_m, 1e-4, 1e-12);
  const SeriesError off = compare(ramp(0.004, 1.0, 2.0, 0.1), reference);
  EXPECT_NEAR(off.force_rms_n, 0.1, 1e-12);
  EXPECT_NEAR(off.force_max_n, 0.1, 1e-12);
  EXPECT_GT(off.force_relative, 0);
  EXPECT_THROW(compare(reference, Series{}), std::invalid_argument);
}

TEST(ReferenceCsv, RoundTripAndDecimation) {
  const auto file = std::filesystem::temp_directory_path() / "hvss_pareto_test_series.csv";
  const Series s = ramp(0.0005, 0.1, 3.0);
  write_series_csv(file, s, "two\ncomment lines", 2);
  const Series back = read_series_csv(file);
  ASSERT_EQ(back.size(), s.size() / 2);
  for (std::size_t i = 0; i < back.size(); ++i) {
    EXPECT_NEAR(back[i].time_s, s[2 * i + 1].time_s, 1e-12);
    EXPECT_NEAR(back[i].force.z(), s[2 * i + 1].force.z(), 1e-8);
    EXPECT_NEAR(back[i].penetration_m, s[2 * i + 1].penetration_m, 1e-12);
  }
  std::filesystem::remove(file);
}

TEST(ReferenceCsv, BadFilesNameLineAndField) {
  const auto file = std::filesystem::temp_directory_path() / "hvss_pareto_test_bad.csv";
  auto error_of = [&](const std::string& content) {
    std::ofstream(file) << content;
    try {
      read_series_csv(file);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string header = "time_s,force_x_n,force_y_n,force_z_n,penetration_m\n";
  EXPECT_THAT(error_of("# c\n" + header + "0.1,0,0,x,0\n"),
              HasSubstr(":3: force_z_n: not a finite"));
  EXPECT_THAT(error_of(header + "0.1,0,0,0\n"), HasSubstr(":2: missing field penetration_m"));
  EXPECT_THAT(error_of(header + "0.2,0,0,0,0\n0.1,0,0,0,0\n"),
              HasSubstr(":3: time_s must increase"));
  EXPECT_THAT(error_of("t,f\n"), HasSubstr(":1: expected the header"));
  EXPECT_THAT(error_of(header), HasSubstr("no samples"));
  std::filesystem::remove(file);
}

TEST(ReferenceCsv, CommittedReferenceReadsBack) {
  // docs/reference_press_tumour.csv, written by hvss-bench reference: the whole 5 s path at
  // 1 kHz, a force while the tool presses (1.5-3.5 s), none once it is withdrawn (4.5 s on).
  const Series ref = read_series_csv(kSource + "/docs/reference_press_tumour.csv");
  ASSERT_GE(ref.size(), 1000u);
  EXPECT_NEAR(ref.back().time_s, 5.0, 1e-3);
  double peak = 0, late = 0;
  for (const auto& s : ref) {
    if (s.time_s > 1.5 && s.time_s < 3.5) peak = std::max(peak, s.force.norm());
    if (s.time_s > 4.6) late = std::max(late, s.force.norm());
  }
  EXPECT_GT(peak, 0.05);
  EXPECT_LT(late, 1e-6);
}

TEST(SceneVariant, ResolutionAndAxes) {
  const auto base = scene::load_scene(kSource + "/scenes/kidney_tumor.pbtxt");
  SceneVariant v;
  v.resolution = "2x";
  v.model = v1::COROTATIONAL_FEM;
  v.server_rate_hz = 500;
  v.backtracking_steps = 4;
  const auto s = apply_variant(base, v);
  EXPECT_THAT(s.objects(0).mesh(), HasSubstr("scenes/meshes/kidney_2x.msh"));
  EXPECT_THAT(s.objects(1).mesh(), HasSubstr("scenes/meshes/tumour_2x.msh"));
  EXPECT_EQ(s.objects(1).model(), v1::COROTATIONAL_FEM);
  EXPECT_DOUBLE_EQ(s.timing().tissue_dt_s(), 0.002);  // one tissue step per 2 ms server period
  EXPECT_EQ(s.backtracking().step_amount(), 4);
  SceneVariant bad;
  bad.resolution = "3x";
  try {
    apply_variant(base, bad);
    FAIL() << "no error for a resolution without meshes";
  } catch (const scene::SceneError& e) {
    EXPECT_THAT(e.what(), HasSubstr("objects[0].mesh"));
    EXPECT_THAT(e.what(), HasSubstr("kidney_3x.msh"));
  }
}

struct MeshCount {
  const char* file;
  int points, tets;
};

TEST(ResampledMeshes, CountsAsTheReadmeStates) {
  // scenes/README.md, "Resampled kidneys": every resampled mesh generate_meshes.sh writes.
  const MeshCount counts[] = {{"kidney_500.msh", 174, 477},    {"kidney_0.25x.msh", 547, 1624},
                              {"kidney_0.5x.msh", 1001, 3226}, {"kidney_2x.msh", 3447, 12684},
                              {"kidney_4x.msh", 6739, 26402},  {"kidney_50k.msh", 12544, 52115},
                              {"tumour_0.25x.msh", 73, 140},   {"tumour_0.5x.msh", 114, 301},
                              {"tumour_2x.msh", 362, 1223},    {"tumour_4x.msh", 669, 2413}};
  for (const auto& c : counts) {
    SCOPED_TRACE(c.file);
    const auto m = mesh::load_mesh(kSource + "/scenes/meshes/" + c.file);
    EXPECT_EQ(static_cast<int>(m.mesh.points.size()), c.points);
    EXPECT_EQ(static_cast<int>(m.mesh.tets.size()), c.tets);
    EXPECT_EQ(m.report.reoriented_tets, 0);
    EXPECT_EQ(m.report.dropped_points, 0);
  }
}

}  // namespace
}  // namespace hvss::bench
