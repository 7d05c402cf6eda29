// hvss-observe joins a running session late and ends with the server's final mesh:
// the real hvss-server and hvss-client (seat 0, pressing the tumour) run on a DDS domain and
// session of their own; the observer starts once the server has been stepping for a while, so it
// starts from the transient-local keyframe and the live deltas, and resynchronises on the next
// periodic keyframe. At the end its reconstruction must equal the server's --final-mesh within
// the codec's bound, and its ParaView series must read back (common/mesh/vtu_reader.h) with the
// last frame holding exactly that reconstruction.
//
// DDS safety: CYCLONEDDS_URI is removed from the children's environment, so they use the
// programs' embedded loopback-only configuration.

#include "common/mesh/vtu_reader.h"
#include "tests/support/child_process.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <thread>

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using hvss::testing::Child;
using hvss::testing::exits_with;
using hvss::testing::read_json;
using hvss::testing::read_text;

const std::string kScene = std::string(HVSS_SOURCE_DIR) + "/scenes/kidney_tumor.pbtxt";

// Waits until `text` appears in the child's log (or the child ends / the time is up).
bool wait_for_log(Child& child, const std::string& text, std::chrono::seconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (child.log().find(text) != std::string::npos) return true;
    if (child.wait(0ms)) return false;
    std::this_thread::sleep_for(100ms);
  }
  return false;
}

struct PvdEntry {
  double time = 0;
  int part = 0;
  std::string file;
};

std::vector<PvdEntry> read_pvd(const fs::path& pvd) {
  const std::string text = read_text(pvd);
  const std::regex entry(
      R"re(<DataSet timestep="([^"]+)" group="" part="(\d+)" file="([^"]+)"/>)re");
  std::vector<PvdEntry> out;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), entry);
       it != std::sregex_iterator(); ++it) {
    out.push_back({std::stod((*it)[1]), std::stoi((*it)[2]), (*it)[3]});
  }
  return out;
}

class Observer : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("hvss_observe_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    domain_ = std::to_string(1 + getpid() % 200);
    session_ = "observe-" + std::to_string(getpid());
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  std::vector<std::string> session_args() const {
    return {"--domain", domain_, "--session", session_};
  }
  const std::vector<std::string> env_{"CYCLONEDDS_URI"};  // removed: embedded loopback config
  fs::path dir_;
  std::string domain_, session_;
};

TEST_F(Observer, LateJoinerEndsWithTheServersFinalMeshAndWritesAParaViewSeries) {
  auto sargs = session_args();
  for (const std::string a : {"--scene", kScene.c_str(), "--duration", "6", "--mesh-rate", "60",
                              "--keyframe-interval", "1"}) {
    sargs.push_back(a);
  }
  sargs.insert(sargs.end(), {"--final-mesh", (dir_ / "server_mesh.json").string(), "--summary-json",
                             (dir_ / "server.json").string()});
  auto cargs = session_args();
  cargs.insert(cargs.end(), {"--device", "sim", "--server", "--scene", kScene, "--duration", "8"});
  Child server("hvss-server", sargs, dir_ / "server.log", env_);
  Child client("hvss-client", cargs, dir_ / "client.log", env_);
  ASSERT_TRUE(server.started() && client.started());

  // Late: the server's first per-second status line means it has stepped for a second, sent its
  // start keyframe, a periodic one and ~60 deltas that this observer never sees.
  ASSERT_TRUE(wait_for_log(server, "Hz, step mean", 60s)) << server.log();
  auto oargs = session_args();
  oargs.insert(oargs.end(),
               {"--scene", kScene, "--until-server-stops", "--duration", "30", "--pvd",
                (dir_ / "series").string(), "--pvd-rate", "4", "--mesh-out",
                (dir_ / "observer_mesh.json").string(), "--summary-json",
                (dir_ / "observer.json").string(), "--png", (dir_ / "snapshot.png").string()});
  Child observer("hvss-observe", oargs, dir_ / "observer.log", env_);
  ASSERT_TRUE(observer.started());

  ASSERT_TRUE(exits_with(server, 0, 40s));
  ASSERT_TRUE(exits_with(observer, 0, 40s));
  client.wait(20s);

  const auto sm = read_json(dir_ / "server_mesh.json");
  const auto om = read_json(dir_ / "observer_mesh.json");
  const auto os = read_json(dir_ / "observer.json");
  ASSERT_TRUE(sm.is_object()) << server.log();
  ASSERT_TRUE(om.is_object() && os.is_object()) << observer.log();
  const auto ss = read_json(dir_ / "server.json");
  ASSERT_TRUE(ss.is_object());
  EXPECT_GT(ss["contact_steps"].get<double>(), 20) << ss.dump();  // the tissue was deformed

  // Late join: the observer saw the server, got keyframes (the transient-local one at least, for
  // each object) and deltas, and holds the final step.
  EXPECT_TRUE(os["saw_server"].get<bool>());
  EXPECT_TRUE(om["at_final_step"].get<bool>()) << observer.log();
  EXPECT_EQ(om["server_step"], sm["step"]);
  const auto& m = os["mesh"];
  EXPECT_GE(m["keyframes_applied"].get<int>(), 2) << m.dump();
  EXPECT_GT(m["deltas_applied"].get<int>(), 10) << m.dump();
  EXPECT_EQ(m["deltas_rejected"]["malformed"].get<int>(), 0) << m.dump();

  const double bound = sm["error_bound_m"].get<double>();
  const auto& so = sm["objects"];
  const auto& oo = om["objects"];
  ASSERT_EQ(so.size(), oo.size());
  ASSERT_GE(so.size(), 2u);
  std::map<std::string, std::vector<double>> final_positions;
  for (std::size_t i = 0; i < so.size(); ++i) {
    ASSERT_EQ(so[i]["name"], oo[i]["name"]);
    EXPECT_TRUE(oo[i]["in_sync"].get<bool>());
    const auto sp = so[i]["positions"].get<std::vector<double>>();
    const auto op = oo[i]["positions"].get<std::vector<double>>();
    ASSERT_EQ(sp.size(), op.size());
    double worst = 0;
    for (std::size_t k = 0; k < sp.size(); ++k) worst = std::max(worst, std::abs(sp[k] - op[k]));
    EXPECT_LE(worst, bound + 1e-12) << so[i]["name"];
    final_positions[oo[i]["name"].get<std::string>()] = op;
  }

  // The ParaView series: a collection listing one .vtu per object per frame, times increasing,
  // every file readable by the project's own reader, the last frame = the final reconstruction.
  const auto entries = read_pvd(dir_ / "series" / "session.pvd");
  const auto frames = os["pvd_frames"].get<std::size_t>();
  EXPECT_GE(frames, 2u) << observer.log();
  ASSERT_EQ(entries.size(), frames * so.size());
  std::map<int, double> last_time;
  std::map<int, hvss::mesh::LoadedMesh> last_mesh;
  for (const auto& e : entries) {
    if (last_time.count(e.part)) {
      EXPECT_GT(e.time, last_time[e.part]) << e.file;
    }
    last_time[e.part] = e.time;
    const auto vtu = dir_ / "series" / e.file;
    ASSERT_TRUE(fs::exists(vtu)) << e.file;
    last_mesh[e.part] = hvss::mesh::read_vtu(read_text(vtu), vtu.string());
    EXPECT_GT(last_mesh[e.part].mesh.tets.size(), 100u) << e.file;  // --pvd-cells volume
  }
  ASSERT_EQ(last_mesh.size(), so.size());
  for (std::size_t part = 0; part < so.size(); ++part) {
    const auto& points = last_mesh[static_cast<int>(part)].mesh.points;
    const auto& expect = final_positions[oo[part]["name"].get<std::string>()];
    ASSERT_EQ(3 * points.size(), expect.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      for (int c = 0; c < 3; ++c) ASSERT_EQ(points[i][c], expect[3 * i + c]) << "part " << part;
    }
  }
  // Time of the last frame = final step / server rate.
  const double rate = ss["configured_rate_hz"].get<double>();
  EXPECT_DOUBLE_EQ(last_time[0], sm["step"].get<double>() / rate);

  // The PNG snapshot (bench/plots/render_snapshot.py): a real PNG file.
  const std::string png = read_text(dir_ / "snapshot.png");
  ASSERT_GT(png.size(), 1000u) << observer.log();
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
}

TEST_F(Observer, RefusesASceneThatDoesNotMatchWhatTheServerSends) {
  // Another scene than the server's (its tumour renamed): the observer must say so and fail,
  // not write frames with the wrong connectivity.
  std::string text = read_text(kScene);
  text = std::regex_replace(text, std::regex(R"(mesh: "meshes/)"),
                            "mesh: \"" + std::string(HVSS_SOURCE_DIR) + "/scenes/meshes/");
  text = std::regex_replace(text, std::regex(R"(name: "tumour")"), "name: \"lump\"");
  const std::string other = (dir_ / "other.pbtxt").string();
  std::ofstream(other) << text;
  auto sargs = session_args();
  sargs.insert(sargs.end(), {"--scene", kScene, "--duration", "4"});
  Child server("hvss-server", sargs, dir_ / "server.log", env_);
  ASSERT_TRUE(server.started());
  auto oargs = session_args();
  oargs.insert(oargs.end(), {"--scene", other, "--duration", "20", "--pvd", (dir_ / "s").string()});
  Child observer("hvss-observe", oargs, dir_ / "observer.log", env_);
  ASSERT_TRUE(exits_with(observer, 1, 40s));
  EXPECT_NE(observer.log().find("is --scene the server's scene file?"), std::string::npos)
      << observer.log();
  server.wait(20s);
}

TEST_F(Observer, PvdWithoutSceneIsAUsageError) {
  Child observer("hvss-observe", {"--pvd", (dir_ / "s").string()}, dir_ / "observer.log", env_);
  ASSERT_TRUE(exits_with(observer, 2, 20s));
  EXPECT_NE(observer.log().find("need --scene"), std::string::npos) << observer.log();
}

}  // namespace
