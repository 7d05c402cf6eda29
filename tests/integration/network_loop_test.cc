// Starts the real hvss-server (networked) and hvss-client (--server, simulated device) on their
// own DDS domain and session (derived from this test's PID, so CTest may run tests in parallel)
// and checks the loop end to end: the client's poses reach the server, the server's force reaches
// the client's device, the round trip is measured, and SIGTERM ends both cleanly.
//
// DDS safety: CYCLONEDDS_URI is removed from the children's environment, so they use the
// programs' embedded loopback-only configuration (common/transport/dds_config.h).

#include "tests/support/child_process.h"
#include "tests/support/mesh_compare.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

namespace {

namespace fs = std::filesystem;
using hvss::testing::Child;
using hvss::testing::read_json;
using namespace std::chrono_literals;

const std::string kScene = std::string(HVSS_SOURCE_DIR) + "/scenes/kidney_tumor.pbtxt";

class NetworkLoop : public testing::Test {
 protected:
  void SetUp() override {
    unsetenv("CYCLONEDDS_URI");  // children inherit: embedded loopback config only
    dir_ = fs::temp_directory_path() / ("hvss_net_" + std::to_string(getpid()));
    fs::create_directories(dir_);
    // Cyclone's default port mapping allows domain ids up to ~230; the session (partition) name
    // is unique per test process too, so even a domain id collision cannot mix two tests.
    domain_ = std::to_string(1 + getpid() % 200);
    session_ = "itest-" + std::to_string(getpid());
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::vector<std::string> server_args(const std::string& duration) const {
    return {"--scene", kScene,       "--domain", domain_,          "--session",
            session_,  "--duration", duration,   "--summary-json", (dir_ / "server.json").string()};
  }
  std::vector<std::string> client_args(const std::string& duration) const {
    return {"--device",
            "sim",
            "--server",
            "--scene",
            kScene,
            "--domain",
            domain_,
            "--session",
            session_,
            "--duration",
            duration,
            "--summary-json",
            (dir_ / "client.json").string()};
  }

  fs::path dir_;
  std::string domain_, session_;
};

TEST_F(NetworkLoop, PoseReachesServerAndForceReachesClient) {
  Child server("hvss-server", server_args("0"), dir_ / "server.log");
  Child client("hvss-client", client_args("6"), dir_ / "client.log");
  ASSERT_TRUE(server.started() && client.started());

  // The client waits for the server (scene build), then runs 6 s of the press_tumour path.
  const auto client_code = client.wait(18s);
  ASSERT_TRUE(client_code.has_value()) << "client did not finish\n" << client.log();
  EXPECT_EQ(*client_code, 0) << client.log();
  server.signal(SIGTERM);
  const auto server_code = server.wait(2s);
  ASSERT_TRUE(server_code.has_value()) << "server did not stop on SIGTERM\n" << server.log();
  EXPECT_EQ(*server_code, 0) << server.log();

  const auto s = read_json(dir_ / "server.json");
  const auto c = read_json(dir_ / "client.json");
  ASSERT_TRUE(s.is_object()) << server.log();
  ASSERT_TRUE(c.is_object()) << client.log();

  // Poses reached the server: it counted the client's commands and stepped on them.
  EXPECT_GT(s["steps"].get<double>(), 200) << s.dump();
  EXPECT_GT(s["commands_received"].get<double>(), 1000) << s.dump();
  EXPECT_GT(s["last_command_seq"].get<double>(), 1000) << s.dump();
  EXPECT_GT(s["contact_steps"].get<double>(), 20) << s.dump();  // the path presses the tumour
  EXPECT_GT(s["mesh_keyframes_sent"].get<double>(), 0) << s.dump();
  EXPECT_EQ(s["dropped"]["ToolCommand"].get<int>(), 0) << s.dump();
  EXPECT_TRUE(s["stopped_by_signal"].get<bool>());

  // Force reached the client: the device pushed back while pressing, and the seq echo measured
  // the round trip.
  EXPECT_GT(c["peak_device_force_n"].get<double>(), 0.05) << c.dump();
  EXPECT_GT(c["server"]["feedback_received"].get<double>(), 100) << c.dump();
  EXPECT_EQ(c["server"]["feedback_dropped"].get<int>(), 0) << c.dump();
  ASSERT_TRUE(c["round_trip_us"].is_object()) << c.dump();
  EXPECT_GT(c["round_trip_us"]["count"].get<double>(), 100) << c.dump();
  EXPECT_GT(c["round_trip_us"]["median"].get<double>(), 0) << c.dump();
  EXPECT_GT(c["round_trip_us"]["p99"].get<double>(), 0) << c.dump();
  // Loopback DDS plus the server step (which may run slower than real time on a loaded machine)
  // and the wait for it: a generous bound that still catches a stuck or mis-stamped echo.
  EXPECT_LT(c["round_trip_us"]["median"].get<double>(), 50'000) << c.dump();

  // Both summaries report the scheduling their loop thread got (common/realtime/realtime.h):
  // FIFO with the servo thread above the simulation thread, or SCHED_OTHER with the reason.
  for (const auto* j : {&s, &c}) {
    const auto& rt = (*j)["realtime"];
    ASSERT_TRUE(rt.is_object()) << j->dump();
    if (rt["policy"] == "SCHED_FIFO")
      EXPECT_EQ(rt["priority"], rt["requested_priority"]) << rt.dump();
    else
      EXPECT_FALSE(rt["refused"].empty()) << rt.dump();
    EXPECT_FALSE(rt["demoted"].get<bool>()) << rt.dump();
  }
  EXPECT_GT(c["realtime"]["requested_priority"].get<int>(),
            s["realtime"]["requested_priority"].get<int>());
}

TEST_F(NetworkLoop, SigtermStopsBothCleanly) {
  Child server("hvss-server", server_args("0"), dir_ / "server.log");
  Child client("hvss-client", client_args("60"), dir_ / "client.log");
  ASSERT_TRUE(server.started() && client.started());
  std::this_thread::sleep_for(4s);  // scene build on both sides, then feedback flowing
  ASSERT_FALSE(client.wait(0ms).has_value()) << client.log();
  ASSERT_FALSE(server.wait(0ms).has_value()) << server.log();

  client.signal(SIGTERM);
  server.signal(SIGTERM);
  const auto client_code = client.wait(2s);
  const auto server_code = server.wait(2s);
  ASSERT_TRUE(client_code.has_value()) << "client did not stop\n" << client.log();
  ASSERT_TRUE(server_code.has_value()) << "server did not stop\n" << server.log();
  EXPECT_EQ(*client_code, 0) << client.log();
  EXPECT_EQ(*server_code, 0) << server.log();

  const auto s = read_json(dir_ / "server.json");
  const auto c = read_json(dir_ / "client.json");
  ASSERT_TRUE(s.is_object()) << server.log();
  ASSERT_TRUE(c.is_object()) << client.log();
  EXPECT_TRUE(s["stopped_by_signal"].get<bool>());
  EXPECT_TRUE(c["stopped_early"].get<bool>());
  EXPECT_GT(s["steps"].get<double>(), 0);
  EXPECT_GT(c["ticks"].get<double>(), 0);
}

TEST_F(NetworkLoop, ServerAloneKeepsItsScheduleAndEndsAfterDuration) {
  Child server("hvss-server", server_args("2"), dir_ / "server.log");
  ASSERT_TRUE(server.started());
  const auto code = server.wait(15s);
  ASSERT_TRUE(code.has_value()) << server.log();
  EXPECT_EQ(*code, 0) << server.log();
  const auto s = read_json(dir_ / "server.json");
  ASSERT_TRUE(s.is_object()) << server.log();
  // No rate band here: a loaded machine may run the steps late and a band would flake. What must
  // hold however late the steps ran is the schedule's accounting (fixed_rate_schedule.h, and
  // its fake-clock unit test): every period of the 500 Hz grid since the start is either stepped
  // or skipped, never both and never twice. A wrong period, relative sleeps that drift, or
  // catch-up bursts all break one of these.
  const auto& sch = s["schedule"];
  ASSERT_TRUE(sch.is_object()) << s.dump();
  EXPECT_DOUBLE_EQ(sch["period_s"].get<double>(), 1.0 / s["configured_rate_hz"].get<double>());
  const auto steps = s["steps"].get<uint64_t>();
  const auto periods = sch["periods"].get<uint64_t>();
  EXPECT_GT(steps, 0u);
  EXPECT_EQ(periods, steps + sch["skipped_periods"].get<uint64_t>()) << s.dump();
  // periods == floor(elapsed / period) or one less (the JSON's decimal rounding: +-1 more).
  const double grid = sch["elapsed_s"].get<double>() / sch["period_s"].get<double>();
  EXPECT_GE(static_cast<double>(periods), std::floor(grid) - 2) << s.dump();
  EXPECT_LE(static_cast<double>(periods), std::floor(grid) + 1) << s.dump();
  // Never more than one step per period: the rate can be too low on a loaded machine, never too
  // high.
  EXPECT_LE(static_cast<double>(steps), grid + 1) << s.dump();
  // It ran for its duration (the schedule started after the scene build) and stopped by itself.
  EXPECT_GE(sch["elapsed_s"].get<double>(), 2.0) << s.dump();
  EXPECT_FALSE(s["stopped_by_signal"].get<bool>());
  // rate_hz is what the status line and summary report: steps over the run's wall time.
  EXPECT_NEAR(s["rate_hz"].get<double>() * s["elapsed_s"].get<double>(), static_cast<double>(steps),
              1e-6 * static_cast<double>(steps))
      << s.dump();
  EXPECT_EQ(s["commands_received"].get<int>(), 0);
  for (const char* key : {"steps", "rate_hz", "step_us", "dropped"}) {
    EXPECT_TRUE(s.contains(key)) << key;
  }
}

// The client rebuilds the server's meshes from keyframes and deltas (client/network/
// mesh_receiver.h) while pressing the tumour, and at the end holds the server's final mesh within
// the codec's bound: each component within max(scale / 2, threshold) (mesh_codec.h). The server
// writes its exact final positions (--final-mesh) and announces the final step in
// SESSION_STOPPING; the client (running longer than the server) waits for that step.
TEST_F(NetworkLoop, ClientMeshMatchesServerFinalMeshWithinTheBound) {
  auto sargs = server_args("4");
  for (const char* a : {"--mesh-rate", "60", "--keyframe-interval", "1"}) sargs.push_back(a);
  sargs.push_back("--final-mesh");
  sargs.push_back((dir_ / "server_mesh.json").string());
  auto cargs = client_args("7");
  for (const char* a : {"--mesh-wait", "10"}) cargs.push_back(a);
  cargs.push_back("--mesh-out");
  cargs.push_back((dir_ / "client_mesh.json").string());
  Child server("hvss-server", sargs, dir_ / "server.log");
  Child client("hvss-client", cargs, dir_ / "client.log");
  ASSERT_TRUE(server.started() && client.started());
  const auto server_code = server.wait(30s);
  ASSERT_TRUE(server_code.has_value()) << server.log();
  EXPECT_EQ(*server_code, 0) << server.log();
  const auto client_code = client.wait(30s);
  ASSERT_TRUE(client_code.has_value()) << client.log();
  EXPECT_EQ(*client_code, 0) << client.log();

  const auto s = read_json(dir_ / "server.json");
  const auto c = read_json(dir_ / "client.json");
  const auto sm = read_json(dir_ / "server_mesh.json");
  const auto cm = read_json(dir_ / "client_mesh.json");
  ASSERT_TRUE(s.is_object() && sm.is_object()) << server.log();
  ASSERT_TRUE(c.is_object() && cm.is_object()) << client.log();
  EXPECT_GT(s["contact_steps"].get<double>(), 20) << s.dump();  // the tissue was deformed
  EXPECT_GT(s["mesh_deltas_sent"].get<double>(), 10) << s.dump();

  const auto& m = c["mesh"];
  ASSERT_TRUE(m.is_object()) << c.dump();
  EXPECT_GT(m["deltas_applied"].get<double>(), 10) << m.dump();
  EXPECT_EQ(m["transport_dropped"]["MeshDelta"].get<int>(), 0) << m.dump();
  EXPECT_EQ(m["transport_dropped"]["MeshKeyframe"].get<int>(), 0) << m.dump();
  EXPECT_EQ(m["deltas_rejected"]["malformed"].get<int>(), 0) << m.dump();

  hvss::testing::expect_meshes_match(sm, cm);
}

}  // namespace
