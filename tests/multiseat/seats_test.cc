// Multi-seat sessions with the real binaries on real DDS: several seats press at once,
// a vanished client's tool is withdrawn within the command lease and the seat can be rejoined,
// an instructor takes a seat over and hands it back, and two sessions on one domain do not see
// each other. Each test process has its own domain id and session names (CTest runs them in
// parallel); CYCLONEDDS_URI is removed, so the children use the embedded loopback-only config.

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/child_process.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using hvss::testing::Child;
using hvss::testing::read_json;

const std::string kScene = std::string(HVSS_SOURCE_DIR) + "/scenes/kidney_tumor.pbtxt";
// The press_tumour path moved from the tumour's top (25, 5, 22.1) mm to the kidney's top near
// its far end (-35, 5, 11.8) mm: a second seat presses there, 60 mm from the first.
const std::vector<std::string> kFarEnd{"--path-offset", "-0.06", "0", "-0.0103"};

class Seats : public testing::Test {
 protected:
  void SetUp() override {
    unsetenv("CYCLONEDDS_URI");
    dir_ = fs::temp_directory_path() / ("hvss_seats_" + std::to_string(getpid()));
    fs::create_directories(dir_);
    domain_ = std::to_string(1 + getpid() % 200);
    session_ = "seats-" + std::to_string(getpid());
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::vector<std::string> server(const std::string& name, int seats,
                                  const std::string& session = "") const {
    return {"--scene",        kScene,
            "--domain",       domain_,
            "--session",      session.empty() ? session_ : session,
            "--duration",     "0",
            "--max-seats",    std::to_string(seats),
            "--summary-json", (dir_ / (name + ".json")).string()};
  }
  std::vector<std::string> client(const std::string& name, int seat, double duration,
                                  std::vector<std::string> extra = {},
                                  const std::string& session = "") const {
    std::vector<std::string> a{"--device",
                               "sim",
                               "--server",
                               "--scene",
                               kScene,
                               "--domain",
                               domain_,
                               "--session",
                               session.empty() ? session_ : session,
                               "--seat",
                               std::to_string(seat),
                               "--duration",
                               std::to_string(duration),
                               "--summary-json",
                               (dir_ / (name + ".json")).string()};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }
  fs::path log(const std::string& name) const { return dir_ / (name + ".log"); }
  // Ends a server with SIGTERM and returns its summary.
  nlohmann::json stop(Child& s, const std::string& name) {
    s.signal(SIGTERM);
    const auto code = s.wait(5s);
    EXPECT_TRUE(code.has_value()) << s.log();
    if (code) {
      EXPECT_EQ(*code, 0) << s.log();
    }
    return read_json(dir_ / (name + ".json"));
  }

  fs::path dir_;
  std::string domain_, session_;
};

// As the server logs client ids ({:016x}).
std::string fmt_hex(uint64_t v) {
  char b[17];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(v));
  return b;
}

const nlohmann::json& seat(const nlohmann::json& server_summary, int s) {
  return server_summary["seats"][static_cast<std::size_t>(s)];
}

TEST_F(Seats, TwoSeatsPressTwoPlacesAtOnce) {
  Child srv("hvss-server", server("server", 2), log("server"));
  Child a("hvss-client", client("a", 0, 6), log("a"));
  Child b("hvss-client", client("b", 1, 6, kFarEnd), log("b"));
  ASSERT_TRUE(srv.started() && a.started() && b.started());
  ASSERT_EQ(a.wait(25s), 0) << a.log();
  ASSERT_EQ(b.wait(5s), 0) << b.log();
  const auto s = stop(srv, "server");
  const auto ca = read_json(dir_ / "a.json"), cb = read_json(dir_ / "b.json");
  ASSERT_TRUE(s.is_object() && ca.is_object() && cb.is_object()) << srv.log();
  ASSERT_EQ(s["seats"].size(), 2u) << s.dump();
  for (int i : {0, 1}) {
    EXPECT_GT(seat(s, i)["commands"].get<double>(), 1000) << s.dump();
    EXPECT_GE(seat(s, i)["joins"].get<int>(), 1) << s.dump();
  }
  // Both tools pressed tissue and both devices pushed back, each with its own seat's feedback.
  for (const auto* c : {&ca, &cb}) {
    EXPECT_GT((*c)["peak_device_force_n"].get<double>(), 0.05) << c->dump();
    EXPECT_GT((*c)["server"]["feedback_received"].get<double>(), 100) << c->dump();
    EXPECT_EQ((*c)["server"]["feedback_not_ours"].get<int>(), 0) << c->dump();
  }
  EXPECT_EQ(s["dropped"]["ToolCommand"].get<int>(), 0) << s.dump();
}

// kill -9 of a client while its tool presses: the server withdraws that tool within the command
// lease (seat 1 leaves), the other seat keeps its feedback, and a new client rejoins seat 1.
TEST_F(Seats, VanishedClientIsWithdrawnAndTheSeatCanBeRejoined) {
  Child srv("hvss-server", server("server", 2), log("server"));
  Child a("hvss-client", client("a", 0, 12), log("a"));
  {
    Child b("hvss-client", client("b", 1, 30, kFarEnd), log("b"));
    ASSERT_TRUE(srv.started() && a.started() && b.started());
    // Until the server has had seat 1's commands for a while (it waits for the scene build).
    const auto until = std::chrono::steady_clock::now() + 20s;
    while (srv.log().find("seat 1: client") == std::string::npos &&
           std::chrono::steady_clock::now() < until) {
      std::this_thread::sleep_for(50ms);
    }
    ASSERT_NE(srv.log().find("seat 1: client"), std::string::npos) << srv.log();
    std::this_thread::sleep_for(2500ms);  // the far-end press is under way
    b.signal(SIGKILL);
    ASSERT_EQ(b.wait(2s), -SIGKILL);
  }
  const auto until = std::chrono::steady_clock::now() + 5s;
  while (srv.log().find("seat 1: no command") == std::string::npos &&
         std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(20ms);
  }
  EXPECT_NE(srv.log().find("seat 1: no command for 250 ms"), std::string::npos) << srv.log();
  ASSERT_FALSE(a.wait(0ms).has_value()) << "seat 0's client must be unaffected\n" << a.log();

  Child b2("hvss-client", client("b2", 1, 3, kFarEnd), log("b2"));
  ASSERT_EQ(b2.wait(20s), 0) << b2.log();
  ASSERT_EQ(a.wait(20s), 0) << a.log();
  const auto s = stop(srv, "server");
  ASSERT_TRUE(s.is_object()) << srv.log();
  EXPECT_GE(seat(s, 1)["joins"].get<int>(), 2) << s.dump();  // the first client, then the rejoin
  EXPECT_GE(seat(s, 1)["leaves"].get<int>(), 2) << s.dump();
  // Seat 0 never left while its client ran (at most once, when it finished).
  EXPECT_EQ(seat(s, 0)["joins"].get<int>(), 1) << s.dump();
  EXPECT_LE(seat(s, 0)["leaves"].get<int>(), 1) << s.dump();
  const auto ca = read_json(dir_ / "a.json"), cb2 = read_json(dir_ / "b2.json");
  EXPECT_GT(ca["peak_device_force_n"].get<double>(), 0.05) << ca.dump();
  EXPECT_GT(cb2["server"]["feedback_received"].get<double>(), 100) << cb2.dump();
}

// An instructor's client (higher ownership strength) takes seat 0 over from the trainee's and
// hands it back by stopping: the trainee's feedback is withheld meanwhile (its watchdog fades the
// force), and the seat is driven by the trainee again afterwards.
TEST_F(Seats, InstructorTakesTheSeatOverAndHandsItBack) {
  Child srv("hvss-server", server("server", 1), log("server"));
  Child trainee("hvss-client", client("trainee", 0, 9), log("trainee"));
  ASSERT_TRUE(srv.started() && trainee.started());
  const auto until = std::chrono::steady_clock::now() + 20s;
  while (srv.log().find("seat 0: client") == std::string::npos &&
         std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(50ms);
  }
  ASSERT_NE(srv.log().find("seat 0: client"), std::string::npos) << srv.log();
  {
    Child instructor("hvss-client", client("instructor", 0, 2, {"--strength", "10"}),
                     log("instructor"));
    ASSERT_EQ(instructor.wait(20s), 0) << instructor.log();
  }
  ASSERT_EQ(trainee.wait(20s), 0) << trainee.log();
  const auto s = stop(srv, "server");
  const auto t = read_json(dir_ / "trainee.json"), i = read_json(dir_ / "instructor.json");
  ASSERT_TRUE(s.is_object() && t.is_object() && i.is_object()) << srv.log();
  // Trainee -> instructor -> trainee.
  EXPECT_GE(seat(s, 0)["driver_changes"].get<int>(), 2) << s.dump() << srv.log();
  EXPECT_GE(t["server"]["takeovers"].get<int>(), 1) << t.dump();
  EXPECT_GT(t["server"]["feedback_not_ours"].get<double>(), 100) << t.dump();
  EXPECT_GT(i["server"]["feedback_received"].get<double>(), 100) << i.dump();
  // The instructor was never displaced (it may see a few of the trainee's feedbacks before its
  // first command reaches the server).
  EXPECT_EQ(i["server"]["takeovers"].get<int>(), 0) << i.dump();
  EXPECT_LT(i["server"]["feedback_not_ours"].get<int>(), 50) << i.dump();
  // The trainee noticed losing the seat, and the server handed it back: its last driver change
  // is to the trainee's client id.
  EXPECT_NE(trainee.log().find("taken over"), std::string::npos) << trainee.log();
  EXPECT_NE(srv.log().find("seat 0: now driven by client " +
                           fmt_hex(t["server"]["client_id"].get<uint64_t>())),
            std::string::npos)
      << srv.log();
}

// Two sessions (DDS partitions) on one domain: each server hears only its own client.
TEST_F(Seats, SessionsOnOneDomainAreIsolated) {
  const std::string a_session = session_ + "-a", b_session = session_ + "-b";
  Child sa("hvss-server", server("sa", 1, a_session), log("sa"));
  Child sb("hvss-server", server("sb", 1, b_session), log("sb"));
  Child c("hvss-client", client("c", 0, 3, {}, a_session), log("c"));
  ASSERT_TRUE(sa.started() && sb.started() && c.started());
  ASSERT_EQ(c.wait(25s), 0) << c.log();
  const auto a = stop(sa, "sa"), b = stop(sb, "sb");
  ASSERT_TRUE(a.is_object() && b.is_object());
  EXPECT_GT(a["commands_received"].get<double>(), 1000) << a.dump();
  EXPECT_EQ(b["commands_received"].get<int>(), 0) << b.dump();
  const auto cs = read_json(dir_ / "c.json");
  EXPECT_GT(cs["server"]["feedback_received"].get<double>(), 100) << cs.dump();
}

}  // namespace
