// hvss-client as a program: exit codes, the no-server notice, the summary JSON and the trace.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <sys/wait.h>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

int run(const std::string& args, const fs::path& log) {
  const std::string cmd =
      std::string(HVSS_BIN_DIR) + "/hvss-client " + args + " > " + log.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class ClientApp : public ::testing::Test {
 protected:
  fs::path dir = fs::temp_directory_path() / ("hvss_client_app_" + std::to_string(::getpid()));
  void SetUp() override { fs::create_directories(dir); }
  void TearDown() override { fs::remove_all(dir); }
};

TEST_F(ClientApp, UnknownOptionExitsTwo) {
  EXPECT_EQ(run("--bogus", dir / "log"), 2);
  EXPECT_EQ(run("--device falcon", dir / "log"), 2);
}

TEST_F(ClientApp, OpenHapticsWithoutTheSdkFailsClearly) {
  EXPECT_EQ(run("--device openhaptics --duration 0.1", dir / "log"), 1);
  EXPECT_NE(slurp(dir / "log").find("built without OpenHaptics"), std::string::npos);
}

TEST_F(ClientApp, VirtualClockRunWritesSummaryAndTrace) {
  const auto summary = dir / "summary.json", trace = dir / "trace.csv";
  ASSERT_EQ(run("--virtual-clock --duration 2 --local-model floor --summary-json " +
                    summary.string() + " --trace " + trace.string(),
                dir / "log"),
            0)
      << slurp(dir / "log");
  const std::string log = slurp(dir / "log");
  EXPECT_NE(log.find("no server"), std::string::npos) << log;
  EXPECT_NE(log.find("floor"), std::string::npos) << log;
  const auto j = nlohmann::json::parse(slurp(summary));
  EXPECT_EQ(j["ticks"], 2000);
  EXPECT_EQ(j["overruns"], 0);
  EXPECT_EQ(j["dropped_trace_rows"], 0);
  EXPECT_GT(j["peak_device_force_n"].get<double>(), 0.1);  // the press reaches the floor
  EXPECT_LE(j["peak_device_force_n"].get<double>(), 2.0);
  EXPECT_EQ(j["variance"].size(), 3u);
  EXPECT_TRUE(j["tick_work_us"].contains("p99"));
  std::ifstream in(trace);
  std::string line;
  int lines = 0;
  while (std::getline(in, line)) ++lines;
  EXPECT_EQ(lines, 2001);  // header + one row per tick
}

// The servo thread's scheduling is reported either way: SCHED_FIFO where this process may
// (root, CAP_SYS_NICE or an RLIMIT_RTPRIO), else SCHED_OTHER with the reason, said once in the
// log; the loop keeps its ticks in both cases.
TEST_F(ClientApp, RealClockRunReportsTheServoThreadsSchedulingEitherWay) {
  const auto summary = dir / "summary.json";
  ASSERT_EQ(run("--duration 0.3 --summary-json " + summary.string(), dir / "log"), 0)
      << slurp(dir / "log");
  const std::string log = slurp(dir / "log");
  const auto first = log.find("real-time (servo thread): asked SCHED_FIFO 80");
  ASSERT_NE(first, std::string::npos) << log;
  EXPECT_EQ(log.find("real-time (servo thread)", first + 1), std::string::npos) << "said once";
  const auto j = nlohmann::json::parse(slurp(summary));
  EXPECT_EQ(j["ticks"], 300);
  const auto& rt = j["realtime"];
  ASSERT_TRUE(rt.is_object()) << j.dump();
  EXPECT_EQ(rt["requested_priority"], 80);
  if (rt["policy"] == "SCHED_FIFO") {
    EXPECT_EQ(rt["priority"], 80);
    EXPECT_GT(rt["rttime_us"]["soft"].get<double>(), 0);
    EXPECT_NE(log.find("got SCHED_FIFO 80"), std::string::npos) << log;
  } else {
    EXPECT_EQ(rt["policy"], "SCHED_OTHER") << rt.dump();
    EXPECT_FALSE(rt["refused"].empty()) << rt.dump();
    EXPECT_NE(log.find("running as a normal thread"), std::string::npos) << log;
  }
}

// Client and server are siblings over common/: the client programs link no server library (no
// simulation, tissue, collision, FCL), only common/scene for the scene file and the hand's path.
TEST_F(ClientApp, ClientProgramsLinkNoServerCode) {
  for (const char* program : {"hvss-client", "hvss-observe"}) {
    const auto symbols = dir / "symbols";
    const std::string cmd =
        std::string("nm -C ") + HVSS_BIN_DIR + "/" + program + " > " + symbols.string() + " 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << program;
    const std::string text = slurp(symbols);
    ASSERT_NE(text.find("hvss::scene::load_scene"), std::string::npos) << program;
    for (const char* server :
         {"hvss::loop::", "hvss::tissue::", "hvss::collision::", "hvss::deformation::",
          "hvss::response::", "hvss::network::", "fcl::"}) {
      EXPECT_EQ(text.find(server), std::string::npos) << program << " links " << server;
    }
  }
}

TEST_F(ClientApp, RtPriorityZeroAndTheVirtualClockRunNormal) {
  const auto summary = dir / "summary.json";
  ASSERT_EQ(run("--duration 0.1 --rt-priority 0 --summary-json " + summary.string(), dir / "log"),
            0);
  auto rt = nlohmann::json::parse(slurp(summary))["realtime"];
  EXPECT_EQ(rt["policy"], "SCHED_OTHER");
  EXPECT_EQ(rt["requested_priority"], 0);
  EXPECT_FALSE(rt["memory_locked"].get<bool>());
  ASSERT_EQ(run("--virtual-clock --duration 0.1 --summary-json " + summary.string(), dir / "log"),
            0);
  rt = nlohmann::json::parse(slurp(summary))["realtime"];
  EXPECT_EQ(rt["policy"], "SCHED_OTHER");  // that loop never sleeps: never FIFO
  EXPECT_NE(slurp(dir / "log").find("off with --virtual-clock"), std::string::npos);
  EXPECT_EQ(run("--rt-priority 100", dir / "log"), 2);
}

}  // namespace
