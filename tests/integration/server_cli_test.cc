// Starts the real hvss-server binary: command-line conventions, --describe on the paper's scene,
// and an offline run whose trace and summary are checked for physical sense.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/wait.h>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

using testing::HasSubstr;

struct Run {
  int code = -1;
  std::string out;  // stdout and stderr together
};

Run run(const std::string& args, bool merge_stderr = true) {
  const std::string cmd = std::string(HVSS_BIN_DIR) + "/hvss-server " + args +
                          (merge_stderr ? " 2>&1" : " 2>/dev/null");
  Run r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), pipe)) r.out += buf.data();
  const int status = pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

const std::string kScene = std::string(HVSS_SOURCE_DIR) + "/scenes/kidney_tumor.pbtxt";

TEST(ServerCli, HelpExitsZero) {
  const auto r = run("--help");
  EXPECT_EQ(r.code, 0);
  EXPECT_THAT(r.out, HasSubstr("--scene"));
  EXPECT_THAT(r.out, HasSubstr("--log-level"));
}

TEST(ServerCli, UnknownOptionExitsTwoWithMessage) {
  const auto r = run("--scene " + kScene + " --frobnicate");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.out, HasSubstr("frobnicate"));
}

TEST(ServerCli, BadLogLevelExitsTwo) {
  EXPECT_EQ(run("--scene " + kScene + " --log-level loud").code, 2);
}

TEST(ServerCli, MissingSceneIsAClearError) {
  const auto r = run("--scene /nonexistent.pbtxt --describe");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.out, HasSubstr("/nonexistent.pbtxt"));
}

TEST(ServerCli, DescribeGivesThePapersCounts) {
  const auto r = run("--scene " + kScene + " --describe --log-level warn", false);
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  // Paper: kidney 1922 / 6538, tumour 206 / 583, tool 54 / 164; within +-10 %.
  const std::map<std::string, std::pair<int, int>> paper{
      {"kidney", {1922, 6538}}, {"tumour", {206, 583}}, {"tool", {54, 164}}};
  ASSERT_EQ(j["objects"].size(), 3u);
  for (const auto& o : j["objects"]) {
    const auto& [points, tets] = paper.at(o["name"].get<std::string>());
    EXPECT_NEAR(o["points"].get<double>(), points, 0.1 * points) << o.dump();
    EXPECT_NEAR(o["tetrahedra"].get<double>(), tets, 0.1 * tets) << o.dump();
    EXPECT_GT(o["surface_triangles"].get<int>(), 0);
  }
}

TEST(ServerCli, OfflinePressTumourRunsAndTouches) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("hvss_cli_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto trace = dir / "t.csv", summary = dir / "s.json";
  const auto r = run("--scene " + kScene + " --offline --trajectory press_tumour --trace " +
                     trace.string() + " --summary-json " + summary.string() + " --log-level warn");
  ASSERT_EQ(r.code, 0) << r.out;

  std::ifstream sj(summary);
  const auto s = nlohmann::json::parse(sj);
  for (const char* key : {"sim_ms", "cpu_ms", "realtime_factor"})
    EXPECT_TRUE(s.contains(key)) << key;
  EXPECT_NEAR(s["sim_ms"].get<double>(), 5000, 5);
  EXPECT_GT(s["step_us"]["p99"].get<double>(), 0);
  EXPECT_EQ(s["non_finite_steps"].get<int>(), 0);
  // Offline runs have no step deadline unless asked (deterministic).
  EXPECT_EQ(s["solver"]["step_budget_us"].get<double>(), 0);
  EXPECT_EQ(s["solver"]["budget_hit_steps"].get<int>(), 0);
  EXPECT_GT(s["solver"]["cg_iterations"].get<long>(), 0);

  // The trace has a row per step; the tool touches, is pushed back (+z) and lets go again.
  std::ifstream in(trace);
  std::string line;
  std::getline(in, line);
  EXPECT_THAT(line, HasSubstr("time_s,tool_x_m"));
  int rows = 0, contacts = 0;
  double max_up = 0;
  bool last_contact = true;
  while (std::getline(in, line)) {
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream f(line);
    double t, x, y, z, fx, fy, fz, pen, us;
    int contact;
    ASSERT_TRUE(f >> t >> x >> y >> z >> contact >> fx >> fy >> fz >> pen >> us) << line;
    ++rows;
    contacts += contact;
    max_up = std::max(max_up, fz);
    last_contact = contact != 0;
    EXPECT_TRUE(std::isfinite(fx) && std::isfinite(fy) && std::isfinite(fz));
  }
  EXPECT_EQ(rows, s["steps"].get<int>());
  EXPECT_GT(contacts, rows / 5);
  // Pressing 5 mm pushes back along +z. The kidney is held only at its hilum, so it bends as a
  // whole and the force stays well below a half-space (Hertz) estimate of ~0.4 N.
  EXPECT_GT(max_up, 0.05);
  EXPECT_FALSE(last_contact);
  std::filesystem::remove_all(dir);
}

// A deadline of 1 % of the period (40 us, less than one linearisation of the kidney): every step
// that solves stops on it after its first CG product, the summary counts them, and the run stays
// finite and still pushes back.
TEST(ServerCli, OfflineStepBudgetIsReportedInTheSummary) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("hvss_cli_budget_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto summary = dir / "s.json";
  const auto r = run("--scene " + kScene +
                     " --offline --trajectory press_tumour --step-budget-fraction 0.01 "
                     "--summary-json " +
                     summary.string() + " --log-level warn");
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream sj(summary);
  const auto s = nlohmann::json::parse(sj);
  const auto& solver = s["solver"];
  EXPECT_NEAR(solver["step_budget_us"].get<double>(), 40, 1e-9);
  EXPECT_GT(solver["budget_hit_steps"].get<int>(), s["steps"].get<int>() / 5);
  EXPECT_EQ(solver["budget_hits"].get<long>(), solver["budget_hit_steps"].get<long>());
  EXPECT_GT(solver["worst_residual_left"].get<double>(), 0);
  EXPECT_EQ(s["non_finite_steps"].get<int>(), 0);
  EXPECT_GT(s["peak_force_n"].get<double>(), 0.05);
  std::filesystem::remove_all(dir);
}

}  // namespace
