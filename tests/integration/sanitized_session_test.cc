// One networked session that a sanitizer stage can judge (docs/RELIABILITY.md,
// Sanitizers): the real hvss-server and hvss-client, with every thread of both (DDS listeners,
// simulation, network, servo, trace writer, signal handling), run on the quarter-resolution kidney
// (scenes/README.md, "Resampled kidneys"), so a build that steps 15-30x slower under ASan or TSan
// still steps often enough to exercise all of it.
//
// It checks what a sanitizer build can keep: both programs exit 0 (a sanitizer report makes them
// exit non-zero: the presets set abort_on_error / halt_on_error), no report in their logs, messages
// flowed both ways, the tool touched the tissue, and the device force stayed finite and within its
// limit. It does not check real time (the server's rate, the round trip, counts per second): the
// other integration tests do that on the Release build, where they mean something.
//
// DDS safety: CYCLONEDDS_URI is removed from the children's environment, so they use the
// programs' embedded loopback-only configuration (common/transport/dds_config.h).

#include "bench/hvss_bench/scene_variant.h"
#include "common/scene/scene_loader.h"
#include "tests/support/child_process.h"

#include <google/protobuf/text_format.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

namespace {

namespace fs = std::filesystem;
using hvss::testing::Child;
using hvss::testing::exits_with;
using hvss::testing::read_json;
using namespace std::chrono_literals;

const fs::path kSceneDir = fs::path(HVSS_SOURCE_DIR) / "scenes";

// The paper's scene at its 0.25x resolution (hvss-bench's scene variant: NAME.msh ->
// NAME_0.25x.msh, mesh paths absolute), as a scene file the programs can read.
std::string quarter_resolution_scene() {
  hvss::bench::SceneVariant v;
  v.resolution = "0.25x";
  const auto scene =
      hvss::bench::apply_variant(hvss::scene::load_scene(kSceneDir / "kidney_tumor.pbtxt"), v);
  std::string text;
  return google::protobuf::TextFormat::PrintToString(scene, &text) ? text : "";
}

// The first line of a sanitizer's report in `log`, or "" if there is none.
std::string sanitizer_report(const std::string& log) {
  static const std::regex report(
      "(ERROR: AddressSanitizer|ERROR: LeakSanitizer|WARNING: ThreadSanitizer|runtime "
      "error:)[^\n]*");
  std::smatch m;
  return std::regex_search(log, m, report) ? m.str() : "";
}

TEST(SanitizedSession, ServerAndClientStayCorrectAtWhateverRateTheBuildAllows) {
  unsetenv("CYCLONEDDS_URI");  // children inherit: embedded loopback config only
  const fs::path dir = fs::temp_directory_path() / ("hvss_sanitized_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string scene_text = quarter_resolution_scene();
  ASSERT_FALSE(scene_text.empty());
  const fs::path scene = dir / "kidney_tumor_0.25x.pbtxt";
  std::ofstream(scene) << scene_text;
  const std::string domain = std::to_string(1 + getpid() % 200);
  const std::string session = "sanitized-" + std::to_string(getpid());

  Child server("hvss-server",
               {"--scene", scene.string(), "--domain", domain, "--session", session, "--duration",
                "0", "--summary-json", (dir / "server.json").string()},
               dir / "server.log");
  // 6 s of the press_tumour path: the press reaches the tumour after about 1 s.
  Child client(
      "hvss-client",
      {"--device", "sim", "--server", "--scene", scene.string(), "--domain", domain, "--session",
       session, "--duration", "6", "--summary-json", (dir / "client.json").string()},
      dir / "client.log");
  ASSERT_TRUE(server.started() && client.started());
  // Generous: a sanitized build loads the scene and starts DDS several times slower.
  EXPECT_TRUE(exits_with(client, 0, 150s));
  server.signal(SIGTERM);
  EXPECT_TRUE(exits_with(server, 0, 60s));
  EXPECT_EQ(sanitizer_report(server.log()), "") << server.log();
  EXPECT_EQ(sanitizer_report(client.log()), "") << client.log();

  const auto s = read_json(dir / "server.json");
  const auto c = read_json(dir / "client.json");
  ASSERT_TRUE(s.is_object()) << server.log();
  ASSERT_TRUE(c.is_object()) << client.log();
  // Both directions carried messages, and the tool touched the tissue.
  EXPECT_GT(s["steps"].get<double>(), 50) << s.dump();
  EXPECT_GT(s["commands_received"].get<double>(), 50) << s.dump();
  EXPECT_GT(s["contact_steps"].get<double>(), 0) << s.dump();
  EXPECT_EQ(s["non_finite_steps"].get<int>(), 0) << s.dump();
  EXPECT_GT(c["server"]["feedback_received"].get<double>(), 20) << c.dump();
  EXPECT_EQ(c["rejected_feedback"].get<int>(), 0) << c.dump();
  // Whatever the rate, the device got a finite force within the PHANToM Desktop's 7.9 N peak.
  const double peak = c["peak_device_force_n"].get<double>();
  EXPECT_TRUE(std::isfinite(peak)) << c.dump();
  EXPECT_LE(peak, 7.9) << c.dump();
  fs::remove_all(dir);
}

}  // namespace
