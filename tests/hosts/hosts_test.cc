// The system across "hosts": hvss-server runs on host srv, a seat-0 hvss-client on
// host a, a seat-1 hvss-client and an hvss-observe on host b, each host a network namespace. The
// namespaces (and a fourth one holding the bridge that joins them) are created and deleted by this
// test; each host namespace has only lo and one veth ("lan0") on the private subnet 10.213.0.0/24,
// so no traffic can reach eth0 or the machine's loopback, and the processes can only find each
// other over the veths. DDS uses the project's LAN config, deploy/cyclonedds/lan.xml (unicast
// discovery to the listed peers, no multicast), with its interface and peer addresses given through
// the environment variables it reads.
//
// Needs root (CAP_SYS_ADMIN + CAP_NET_ADMIN) and a kernel with network namespaces, veth and
// bridge: where that is refused the test says what failed and is skipped.

#include "tests/support/child_process.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using hvss::testing::Child;
using hvss::testing::exits_with;
using hvss::testing::read_json;
using hvss::testing::read_text;

const std::string kScene = std::string(HVSS_SOURCE_DIR) + "/scenes/kidney_tumor.pbtxt";
const std::string kLanXml = std::string(HVSS_SOURCE_DIR) + "/deploy/cyclonedds/lan.xml";

struct Host {
  std::string role;  // srv, a, b
  std::string address;
};

class Hosts : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("hvss_hosts_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    if (geteuid() != 0)
      GTEST_SKIP() << "needs root for ip netns (running as uid " << geteuid() << ")";
    remove_stale_namespaces();
    prefix_ = "hvss-" + std::to_string(getpid()) + "-";
    std::string why;
    if (!run("ip netns add " + ns("lan"), why)) {
      GTEST_SKIP() << "the kernel refused a network namespace (" << why
                   << "): the across-hosts test cannot run here";
    }
    made_.push_back(ns("lan"));
    const std::vector<std::string> setup{
        "ip -n " + ns("lan") + " link add br0 type bridge",
        "ip -n " + ns("lan") + " link set br0 up",
    };
    for (const auto& c : setup) ASSERT_TRUE(run(c, why)) << c << ": " << why;
    for (const Host& h : hosts_) {
      ASSERT_TRUE(run("ip netns add " + ns(h.role), why)) << why;
      made_.push_back(ns(h.role));
      const std::vector<std::string> cmds{
          // Created directly in their namespaces: nothing appears in the test's own namespace.
          "ip link add lan0 netns " + ns(h.role) + " type veth peer name p-" + h.role + " netns " +
              ns("lan"),
          "ip -n " + ns("lan") + " link set p-" + h.role + " master br0 up",
          "ip -n " + ns(h.role) + " addr add " + h.address + "/24 dev lan0",
          "ip -n " + ns(h.role) + " link set lan0 up",
          "ip -n " + ns(h.role) + " link set lo up",
      };
      for (const auto& c : cmds) {
        if (!run(c, why)) GTEST_SKIP() << "'" << c << "' was refused (" << why << ")";
      }
    }
  }

  void TearDown() override {
    std::string why;
    for (auto it = made_.rbegin(); it != made_.rend(); ++it) run("ip netns del " + *it, why);
    if (!HasFailure()) fs::remove_all(dir_);
  }

  std::string ns(const std::string& role) const { return prefix_ + role; }

  // Runs a shell command, its output into `why` on failure.
  bool run(const std::string& cmd, std::string& why) const {
    const fs::path out = dir_ / "cmd.log";
    const int rc = std::system((cmd + " > " + out.string() + " 2>&1").c_str());
    why = read_text(out);
    while (!why.empty() && why.back() == '\n') why.pop_back();
    if (rc != 0 && why.empty()) why = "exit status " + std::to_string(rc);
    return rc == 0;
  }

  // Namespaces a killed earlier run of this test left behind (its pid no longer exists).
  void remove_stale_namespaces() const {
    std::string list;
    if (!run("ip netns list", list)) return;
    const std::regex name(R"(^(hvss-(\d+)-\w+))");
    std::istringstream lines(list);
    std::string line, why;
    while (std::getline(lines, line)) {
      std::smatch m;
      if (std::regex_search(line, m, name) && !fs::exists("/proc/" + m[2].str())) {
        run("ip netns del " + m[1].str(), why);
      }
    }
  }

  // An hvss program inside a host namespace, with lan.xml on that host's veth and every host as a
  // unicast peer. The programs never see the test's own environment's CYCLONEDDS_URI.
  Child start(const std::string& role, const std::string& program,
              const std::vector<std::string>& args, const std::string& log) {
    std::vector<std::string> argv{"/usr/sbin/ip", "netns", "exec", ns(role)};
    const auto cmd = Child::command(program, args);
    argv.insert(argv.end(), cmd.begin(), cmd.end());
    return Child(argv, dir_ / log,
                 {"CYCLONEDDS_URI=file://" + kLanXml, "HVSS_LAN_INTERFACE=lan0",
                  "HVSS_PEER_SERVER=" + hosts_[0].address, "HVSS_PEER_SEAT1=" + hosts_[1].address,
                  "HVSS_PEER_SEAT2=" + hosts_[2].address});
  }

  std::vector<std::string> session(std::vector<std::string> args) const {
    args.insert(args.end(), {"--domain", "7", "--session", "hosts-" + std::to_string(getpid())});
    return args;
  }

  const std::vector<Host> hosts_{{"srv", "10.213.0.1"}, {"a", "10.213.0.2"}, {"b", "10.213.0.3"}};
  std::vector<std::string> made_;
  std::string prefix_;
  fs::path dir_;
};

TEST_F(Hosts, ServerTwoSeatsAndAnObserverInSeparateNamespacesOverTheLanConfig) {
  Child server =
      start("srv", "hvss-server",
            session({"--scene", kScene, "--max-seats", "2", "--duration", "9", "--mesh-rate", "30",
                     "--summary-json", (dir_ / "server.json").string(), "--final-mesh",
                     (dir_ / "server_mesh.json").string()}),
            "server.log");
  Child client =
      start("a", "hvss-client",
            session({"--device", "sim", "--server", "--scene", kScene, "--duration", "5",
                     "--wait-server", "30", "--summary-json", (dir_ / "client.json").string()}),
            "client.log");
  // Seat 1 presses the far end of the kidney (tests/multiseat/seats_test.cc's offset).
  Child client1 =
      start("b", "hvss-client",
            session({"--device", "sim", "--server", "--scene", kScene, "--seat", "1",
                     "--path-offset", "-0.06", "0", "-0.0103", "--duration", "5", "--wait-server",
                     "30", "--summary-json", (dir_ / "client1.json").string()}),
            "client1.log");
  Child observer = start("b", "hvss-observe",
                         session({"--until-server-stops", "--duration", "60", "--mesh-out",
                                  (dir_ / "observer_mesh.json").string(), "--summary-json",
                                  (dir_ / "observer.json").string()}),
                         "observer.log");
  ASSERT_TRUE(server.started() && client.started() && client1.started() && observer.started());

  for (auto* c : {&client, &client1, &server, &observer}) {
    ASSERT_TRUE(exits_with(*c, 0, 90s));
  }
  // They used the LAN config, not the embedded loopback one.
  EXPECT_NE(server.log().find("DDS config: CYCLONEDDS_URI"), std::string::npos) << server.log();

  const auto s = read_json(dir_ / "server.json");
  const auto c = read_json(dir_ / "client.json");
  const auto c1 = read_json(dir_ / "client1.json");
  const auto o = read_json(dir_ / "observer.json");
  const auto sm = read_json(dir_ / "server_mesh.json");
  const auto om = read_json(dir_ / "observer_mesh.json");
  ASSERT_TRUE(s.is_object() && sm.is_object()) << server.log();
  ASSERT_TRUE(c.is_object()) << client.log();
  ASSERT_TRUE(c1.is_object()) << client1.log();
  ASSERT_TRUE(o.is_object() && om.is_object()) << observer.log();

  // Commands crossed from hosts a and b to the server, each seat's feedback came back.
  ASSERT_EQ(s["seats"].size(), 2u) << s.dump();
  for (int seat = 0; seat < 2; ++seat) {
    EXPECT_GT(s["seats"][seat]["commands"].get<double>(), 500) << s.dump();
  }
  EXPECT_GT(s["contact_steps"].get<double>(), 20) << s.dump();
  for (const auto* j : {&c, &c1}) {
    EXPECT_GT((*j)["server"]["feedback_received"].get<double>(), 100) << j->dump();
    EXPECT_GT((*j)["peak_device_force_n"].get<double>(), 0.05) << j->dump();
    EXPECT_GT((*j)["round_trip_us"]["count"].get<double>(), 100) << j->dump();
  }
  // The observer on host b ended with the server's final mesh.
  EXPECT_TRUE(om["at_final_step"].get<bool>()) << observer.log();
  const double bound = sm["error_bound_m"].get<double>();
  ASSERT_EQ(sm["objects"].size(), om["objects"].size());
  for (std::size_t i = 0; i < sm["objects"].size(); ++i) {
    const auto sp = sm["objects"][i]["positions"].get<std::vector<double>>();
    const auto op = om["objects"][i]["positions"].get<std::vector<double>>();
    ASSERT_EQ(sp.size(), op.size());
    double worst = 0;
    for (std::size_t k = 0; k < sp.size(); ++k) worst = std::max(worst, std::abs(sp[k] - op[k]));
    EXPECT_LE(worst, bound + 1e-12) << sm["objects"][i]["name"];
  }
}

}  // namespace
