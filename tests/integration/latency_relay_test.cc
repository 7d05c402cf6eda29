// Latency injection with real processes on real DDS (loopback, embedded config):
//  - hvss-relay between a server on domain A and a client on domain B with a fixed delay: the
//    client's measured round trip grows by about twice the delay and the session still works
//    (the server's force reaches the client's device, the command seq comes back);
//  - the same through hvss-client's own --net-delay (both directions in-process, no relay).
// The delay line guarantees the lower bound (2 x delay); the upper bound is a generous band
// (loopback adds ~1-5 ms plus the wait for the server's next 4 ms step, and a loaded machine
// more), and is checked on the median, never on a single sample.
//
// Domains and sessions are derived from the test's PID (CTest may run tests in parallel).

#include "tests/support/child_process.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace {

using hvss::testing::Child;
using hvss::testing::read_json;
namespace fs = std::filesystem;
using namespace std::chrono_literals;

const std::string kScene = std::string(HVSS_SOURCE_DIR) + "/scenes/kidney_tumor.pbtxt";
constexpr double kDelayMs = 30;

class LatencyRelay : public testing::Test {
 protected:
  void SetUp() override {
    unsetenv("CYCLONEDDS_URI");  // children inherit: embedded loopback config only
    dir_ = fs::temp_directory_path() / ("hvss_relay_" + std::to_string(getpid()));
    fs::create_directories(dir_);
    const int base = 1 + 2 * (getpid() % 100);  // two ids per test process, below ~230
    domain_a_ = std::to_string(base);
    domain_b_ = std::to_string(base + 1);
    session_ = "relay-" + std::to_string(getpid());
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::vector<std::string> server_args(const std::string& domain) const {
    return {"--scene", kScene,       "--domain", domain,           "--session",
            session_,  "--duration", "7",        "--summary-json", (dir_ / "server.json").string()};
  }
  std::vector<std::string> client_args(const std::string& domain) const {
    return {"--device",
            "sim",
            "--server",
            "--scene",
            kScene,
            "--domain",
            domain,
            "--session",
            session_,
            "--duration",
            "4",
            "--wait-server",
            "20",
            "--summary-json",
            (dir_ / "client.json").string()};
  }

  // Waits for the client (and server), then checks the session worked and returns the client's
  // median round trip in ms.
  double finish(Child& server, Child& client) {
    const auto client_code = client.wait(60s);
    EXPECT_TRUE(client_code.has_value()) << client.log();
    EXPECT_EQ(client_code.value_or(-1), 0) << client.log();
    const auto server_code = server.wait(60s);
    EXPECT_EQ(server_code.value_or(-1), 0) << server.log();
    const auto s = read_json(dir_ / "server.json");
    const auto c = read_json(dir_ / "client.json");
    if (!s.is_object() || !c.is_object()) {
      ADD_FAILURE() << "no summaries\n" << server.log() << client.log();
      return -1;
    }
    // The session works through the degraded link: poses arrive, force reaches the device.
    EXPECT_GT(s["commands_received"].get<double>(), 100) << s.dump();
    EXPECT_GT(c["accepted_feedback"].get<double>(), 100) << c.dump();
    EXPECT_GT(c["peak_device_force_n"].get<double>(), 0.05) << c.dump();
    EXPECT_EQ(c["rejected_feedback"].get<double>(), 0) << c.dump();
    // The command seq comes back (round trips measured from the echo).
    const auto& rt = c["round_trip_us"];
    EXPECT_GT(rt["count"].get<double>(), 100) << c.dump();
    return rt["median"].get<double>() * 1e-3;
  }

  fs::path dir_;
  std::string domain_a_, domain_b_, session_;
};

TEST_F(LatencyRelay, RelayBetweenDomainsAddsTwiceItsDelayToTheRoundTrip) {
  Child relay("hvss-relay",
              {"--domain-a", domain_a_, "--domain-b", domain_b_, "--session-a", session_,
               "--duration", "12", "--net-delay", std::to_string(kDelayMs), "--summary-json",
               (dir_ / "relay.json").string()},
              dir_ / "relay.log");
  Child server("hvss-server", server_args(domain_a_), dir_ / "server.log");
  Child client("hvss-client", client_args(domain_b_), dir_ / "client.log");
  ASSERT_TRUE(relay.started() && server.started() && client.started());
  const double median_ms = finish(server, client);
  EXPECT_GE(median_ms, 2 * kDelayMs) << client.log();
  EXPECT_LE(median_ms, 2 * kDelayMs + 60) << client.log();
  relay.signal(SIGTERM);
  const auto code = relay.wait(30s);
  ASSERT_TRUE(code.has_value()) << relay.log();
  EXPECT_EQ(*code, 0) << relay.log();
  EXPECT_NE(relay.log().find("latency injection"), std::string::npos) << relay.log();
  const auto r = read_json(dir_ / "relay.json");
  ASSERT_TRUE(r.is_object()) << relay.log();
  // Commands went A <- B, feedback and the mesh streams A -> B; nothing came back on itself.
  const auto& t = r["topics"];
  EXPECT_GT(t["ToolCommand"]["b_to_a"]["forwarded"].get<double>(), 100) << r.dump();
  EXPECT_GT(t["Feedback"]["a_to_b"]["forwarded"].get<double>(), 100) << r.dump();
  EXPECT_GT(t["MeshKeyframe"]["a_to_b"]["forwarded"].get<double>(), 0) << r.dump();
  EXPECT_EQ(t["ToolCommand"]["a_to_b"]["received"].get<double>(), 0) << r.dump();
  EXPECT_EQ(t["Feedback"]["b_to_a"]["received"].get<double>(), 0) << r.dump();
}

TEST_F(LatencyRelay, ClientFlagsAddTwiceTheDelayInProcess) {
  Child server("hvss-server", server_args(domain_a_), dir_ / "server.log");
  auto args = client_args(domain_a_);
  args.insert(args.end(), {"--net-delay", std::to_string(kDelayMs)});
  Child client("hvss-client", args, dir_ / "client.log");
  ASSERT_TRUE(server.started() && client.started());
  const double median_ms = finish(server, client);
  EXPECT_GE(median_ms, 2 * kDelayMs) << client.log();
  EXPECT_LE(median_ms, 2 * kDelayMs + 60) << client.log();
  // The run says it is degraded.
  EXPECT_NE(client.log().find("latency injection (degraded link"), std::string::npos)
      << client.log();
}

TEST_F(LatencyRelay, BadLatencyFlagsAreRefusedByName) {
  // Uniform jitter wider than the delay would need negative delays.
  Child client("hvss-client",
               {"--device", "sim", "--server", "--scene", kScene, "--domain", domain_a_,
                "--net-delay", "5", "--net-jitter", "10", "--duration", "1"},
               dir_ / "client.log");
  const auto code = client.wait(30s);
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 1) << client.log();
  EXPECT_NE(client.log().find("--net-jitter"), std::string::npos) << client.log();
  // The relay refuses to relay a session into itself.
  Child relay("hvss-relay", {"--domain-a", domain_a_, "--domain-b", domain_a_, "--duration", "1"},
              dir_ / "relay.log");
  const auto rc = relay.wait(30s);
  ASSERT_TRUE(rc.has_value());
  EXPECT_EQ(*rc, 1) << relay.log();
  EXPECT_NE(relay.log().find("same domain and session"), std::string::npos) << relay.log();
}

}  // namespace
