// hvss-view in a real browser (docs/VIEW.md): Debian's Chromium, headless with
// SwiftShader's WebGL, driven through its DevTools protocol (tests/support/chromium.h), watches a
// real hvss-server + hvss-client session on a DDS domain and session of their own:
//  * the page draws the meshes (every vertex of both objects), the tool moves, and at the end the
//    positions the page holds are the server's final mesh (--final-mesh) within the deltas'
//    quantisation (plus float32 rounding);
//  * the client's forces it plots (response, mapped, device) are the client's trace, sample for
//    sample, and the server's response force arrives;
//  * screenshots at rest and pressed differ where the tool is, and not in an empty corner;
//  * the banner says the session ended, and the page resumes by itself with the next server;
//  * everything the page loaded came from hvss-view (no other host resolves in this browser).
// Without a browser: the token is required for page, files and socket (403 and nothing else), a
// malformed socket message closes that socket only, and a non-loopback address needs --token.
//
// DDS safety: CYCLONEDDS_URI is removed from the children's environment (the programs' embedded
// loopback-only configuration). The browser and every child are killed at the end, pass or fail.

#include "tests/support/child_process.h"
#include "tests/support/chromium.h"
#include "tests/support/png_decode.h"
#include "tests/support/ws_client.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <thread>

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using hvss::testing::Child;
using hvss::testing::Chromium;
using hvss::testing::DevTools;
using hvss::testing::exits_with;
using hvss::testing::read_json;
using hvss::testing::read_text;
using nlohmann::json;

const std::string kScene = std::string(HVSS_SOURCE_DIR) + "/scenes/kidney_tumor.pbtxt";

// The port hvss-view logs ("open http://127.0.0.1:PORT/"), once it has.
std::optional<uint16_t> view_port(Child& view, std::chrono::seconds timeout) {
  const std::regex url(R"(open http://127\.0\.0\.1:(\d+)/)");
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    std::smatch m;
    const std::string log = view.log();
    if (std::regex_search(log, m, url)) return static_cast<uint16_t>(std::stoi(m[1]));
    if (view.wait(0ms)) return std::nullopt;
    std::this_thread::sleep_for(50ms);
  }
  return std::nullopt;
}

// Polls `expression` in the page until it is true; false on timeout. While the page is still
// loading there is no context to evaluate in: that counts as not yet.
bool wait_in_page(DevTools& page, const std::string& expression, std::chrono::seconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    try {
      if (page.evaluate("!!(" + expression + ")") == true) return true;
    } catch (const std::runtime_error&) {
    }
    std::this_thread::sleep_for(100ms);
  }
  return false;
}

// The page's own screenshot (its button's PNG: the 3-D view rendered now) and where seat 0's tool
// is in it, taken together (no message is handled in between).
struct Shot {
  hvss::testing::Image image;
  json tool;
};
Shot shoot(DevTools& page) {
  const json r = page.evaluate("({tool: hvss.toolScreen(0), png: hvss.screenshot()})");
  const std::string url = r["png"].get<std::string>();
  const std::string prefix = "data:image/png;base64,";
  if (url.rfind(prefix, 0) != 0)
    throw std::runtime_error("not a PNG data URL: " + url.substr(0, 40));
  return {hvss::testing::decode_png(DevTools::base64_decode(url.substr(prefix.size()))), r["tool"]};
}

// The client's trace (CSV): command_seq -> the row's values by column name.
std::map<uint64_t, std::map<std::string, double>> read_trace(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) names.push_back(c);
  std::map<uint64_t, std::map<std::string, double>> rows;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::map<std::string, double> row;
    std::size_t i = 0;
    for (std::string c; std::getline(ls, c, ',') && i < names.size(); ++i)
      row[names[i]] = std::stod(c);
    rows[static_cast<uint64_t>(row["command_seq"])] = row;
  }
  return rows;
}

class View : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("hvss_view_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    domain_ = std::to_string(1 + (getpid() + 57) % 200);
    session_ = "view-" + std::to_string(getpid());
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  std::vector<std::string> session_args() const {
    return {"--domain", domain_, "--session", session_};
  }
  std::vector<std::string> server_args(const std::string& tag) const {
    auto a = session_args();
    a.insert(a.end(), {"--scene", kScene, "--duration", "60", "--mesh-rate", "30", "--final-mesh",
                       (dir_ / (tag + "_mesh.json")).string(), "--summary-json",
                       (dir_ / (tag + ".json")).string()});
    return a;
  }
  const std::vector<std::string> env_{"CYCLONEDDS_URI"};  // removed: embedded loopback config
  fs::path dir_;
  std::string domain_, session_;
};

TEST_F(View, PageShowsTheLiveSessionAndEndsWithTheServersFinalMesh) {
  if (!Chromium::available()) GTEST_SKIP() << "no " << hvss::testing::kChromium;
  auto vargs = session_args();
  vargs.insert(vargs.end(), {"--scene", kScene, "--listen", "127.0.0.1:0", "--summary-json",
                             (dir_ / "view.json").string()});
  Child view("hvss-view", vargs, dir_ / "view.log", env_);
  ASSERT_TRUE(view.started());
  const auto port = view_port(view, 30s);
  ASSERT_TRUE(port) << view.log();
  const std::string origin = "http://127.0.0.1:" + std::to_string(*port);

  // The server first, so the page has meshes at rest before any tool enters.
  auto server =
      std::make_unique<Child>("hvss-server", server_args("server"), dir_ / "server.log", env_);
  Chromium browser(origin + "/", dir_ / "profile", dir_ / "chromium.log", 900, 600);
  ASSERT_TRUE(browser.started());
  const auto devtools_port = browser.devtools_port(30s);
  ASSERT_TRUE(devtools_port) << read_text(dir_ / "chromium.log");
  DevTools page(*devtools_port);

  ASSERT_TRUE(wait_in_page(page,
                           "window.hvss && hvss.stats.vertices.kidney > 0 && "
                           "hvss.stats.lastStepShown > 0 && hvss.stats.sessionState === 'running'",
                           60s))
      << page.evaluate("JSON.stringify(window.hvss && hvss.stats)") << "\n"
      << view.log() << server->log();
  // Every vertex of both objects is drawn (surface triangles over the scene's points).
  const json stats0 = page.evaluate("hvss.stats");
  EXPECT_EQ(stats0["vertices"]["kidney"], 1832);
  EXPECT_EQ(stats0["vertices"]["tumour"], 211);
  EXPECT_FALSE(page.evaluate("hvss.banner().visible").get<bool>());
  const Shot rest = shoot(page);
  EXPECT_TRUE(rest.tool.is_null());  // no tool yet
  // DevTools' own screenshot of the whole page (panels included) is a PNG too.
  EXPECT_GT(hvss::testing::decode_png(page.screenshot()).width, 0);

  // The client presses the tumour (press_tumour: touch at 1.5 s, pressed 2.3-3.5 s).
  auto cargs = session_args();
  cargs.insert(cargs.end(), {"--device", "sim", "--server", "--scene", kScene, "--duration", "5",
                             "--trace", (dir_ / "client.csv").string()});
  Child client("hvss-client", cargs, dir_ / "client.log", env_);
  ASSERT_TRUE(client.started());
  ASSERT_TRUE(wait_in_page(page,
                           "hvss.toolScreen(0) && hvss.stats.force[0] && "
                           "Math.hypot(...hvss.stats.force[0]) > 0.05",
                           30s))
      << page.evaluate("JSON.stringify(hvss.stats)") << "\n"
      << client.log();
  const Shot pressed = shoot(page);
  const json& tool = pressed.tool;
  ASSERT_TRUE(tool.is_object());
  const int x = static_cast<int>(tool["x"].get<double>()),
            y = static_cast<int>(tool["y"].get<double>());
  const int r = std::max(6, static_cast<int>(tool["r"].get<double>()));
  const double at_tool =
      hvss::testing::mean_difference(rest.image, pressed.image, x - r, y - r, x + r, y + r);
  const double corner = hvss::testing::mean_difference(rest.image, pressed.image, 5, 5, 60, 60);
  EXPECT_GT(at_tool, 10.0) << "tool at " << tool.dump();
  std::cout << "screenshots: mean difference " << at_tool << " at the tool, " << corner
            << " in the corner\n";
  EXPECT_EQ(corner, 0.0);

  // The client ends; the tool leaves; then the server stops: final keyframe, SESSION_STOPPING.
  ASSERT_TRUE(exits_with(client, 0, 30s));
  std::this_thread::sleep_for(500ms);
  server->signal(SIGINT);
  ASSERT_TRUE(exits_with(*server, 0, 30s));
  const json sm = read_json(dir_ / "server_mesh.json");
  ASSERT_TRUE(sm.is_object()) << server->log();
  const uint64_t final_step = sm["step"].get<uint64_t>();
  ASSERT_TRUE(wait_in_page(page,
                           "hvss.stats.sessionState === 'ended' && hvss.stats.lastStepShown === " +
                               std::to_string(final_step) + " && hvss.banner().visible",
                           20s))
      << page.evaluate("JSON.stringify({s: hvss.stats, steps: hvss.objectSteps()})") << "\n"
      << view.log();
  EXPECT_NE(page.evaluate("hvss.banner().text").get<std::string>().find("ended"),
            std::string::npos);

  // Positions: the server's exact final mesh within the codec's bound, + float32 rounding.
  const double bound = sm["error_bound_m"].get<double>() + 1e-7;
  for (const auto& o : sm["objects"]) {
    const std::string name = o["name"];
    const auto expect = o["positions"].get<std::vector<double>>();
    const json got = page.evaluate("hvss.positions('" + name + "')");
    ASSERT_EQ(got.size(), expect.size()) << name;
    double worst = 0;
    for (std::size_t k = 0; k < expect.size(); ++k)
      worst = std::max(worst, std::abs(got[k].get<double>() - expect[k]));
    EXPECT_LE(worst, bound) << name;
    EXPECT_EQ(page.evaluate("hvss.objectSteps()")[name], final_step) << name;
  }

  // The tool moved: its poses span the press path (above, down 10 mm, a stroke along x).
  const json path = page.evaluate("hvss.toolPath[0]");
  ASSERT_GT(path.size(), 20u);
  double extent = 0;
  for (const auto& p : path) {
    for (const auto& q : path) {
      extent = std::max(extent, std::hypot(p[1].get<double>() - q[1].get<double>(),
                                           p[2].get<double>() - q[2].get<double>(),
                                           p[3].get<double>() - q[3].get<double>()));
    }
  }
  EXPECT_GT(extent, 0.008);

  // Forces: every client sample the page holds is the trace's row of that tick, to the 9
  // significant digits of the page protocol; the server's response force came with contact.
  const auto trace = read_trace(dir_ / "client.csv");
  const json client_samples = page.evaluate("hvss.samples.client[0]");
  ASSERT_GT(client_samples.size(), 100u);
  std::size_t matched = 0;
  double worst_force = 0;
  for (const auto& s : client_samples) {
    const auto it = trace.find(s[0].get<uint64_t>());
    if (it == trace.end()) continue;
    ++matched;
    int k = 2;
    for (const char* series : {"response", "mapped", "device"}) {
      for (const char* axis : {"x", "y", "z"}) {
        const double want = it->second.at(std::string(series) + "_" + axis + "_n");
        worst_force =
            std::max(worst_force, std::abs(s[k++].get<double>() - want) / (1e-9 + std::abs(want)));
      }
    }
  }
  EXPECT_EQ(matched, client_samples.size());
  EXPECT_LT(worst_force, 1e-7);
  const json raw = page.evaluate("hvss.samples.raw[0]");
  ASSERT_GT(raw.size(), 50u);
  double peak = 0;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    peak = std::max(peak, std::hypot(raw[i][2].get<double>(), raw[i][3].get<double>(),
                                     raw[i][4].get<double>()));
    if (i > 0) {
      EXPECT_GT(raw[i][0].get<uint64_t>(), raw[i - 1][0].get<uint64_t>());
    }
  }
  EXPECT_GT(peak, 0.05);  // the press reads about the tissue's reaction, ~0.1-0.3 N

  // The page's own figures: frames drawn, mesh work per update measured.
  const json stats1 = page.evaluate(
      "({frames: hvss.stats.framesDrawn, updates: hvss.stats.meshUpdates, "
      "work: hvss.stats.meshWorkMedianMs, errors: hvss.stats.meshErrors})");
  EXPECT_GT(stats1["frames"].get<int>(), 10);
  EXPECT_GT(stats1["updates"].get<int>(), 10);
  EXPECT_GT(stats1["work"].get<double>(), 0.0);
  EXPECT_EQ(stats1["errors"], 0);
  EXPECT_EQ(page.evaluate("hvss.errors"), json::array());
  std::cout << "page: " << stats1.dump() << "\n";

  // Offline: everything the page loaded came from hvss-view.
  const json loaded = page.evaluate("performance.getEntriesByType('resource').map(e => e.name)");
  EXPECT_GE(loaded.size(), 4u);
  for (const auto& u : loaded) EXPECT_EQ(u.get<std::string>().rfind(origin + "/", 0), 0u) << u;

  // The session returns: a new server on the same session; the page resets and follows it.
  const int generation = page.evaluate("hvss.stats.generation").get<int>();
  server =
      std::make_unique<Child>("hvss-server", server_args("server2"), dir_ / "server2.log", env_);
  ASSERT_TRUE(wait_in_page(page,
                           "hvss.stats.generation > " + std::to_string(generation) +
                               " && hvss.stats.sessionState === 'running' && "
                               "!hvss.banner().visible && hvss.stats.meshUpdates > 0",
                           40s))
      << page.evaluate("JSON.stringify({s: hvss.stats, b: hvss.banner()})") << "\n"
      << view.log() << server->log();
  server->signal(SIGINT);
  EXPECT_TRUE(exits_with(*server, 0, 30s));
  page.close_browser();
  browser.kill_all();
  view.signal(SIGINT);
  ASSERT_TRUE(exits_with(view, 0, 20s));
  const json vs = read_json(dir_ / "view.json");
  ASSERT_TRUE(vs.is_object());
  EXPECT_GE(vs["peak_connections"].get<int>(), 1);
  EXPECT_GT(vs["latency_ms"]["count"].get<int>(), 10);
  EXPECT_EQ(vs["sockets_closed_malformed"], 0);
  std::cout << "viewer: step -> page median " << vs["latency_ms"]["median"] << " ms\n";
  EXPECT_TRUE(Chromium::processes_with((dir_ / "profile").string()).empty());
}

TEST_F(View, TokenGuardsEveryRequestAndAMalformedMessageClosesOnlyItsSocket) {
  const std::string token = "s3cret-token";
  auto vargs = session_args();
  vargs.insert(vargs.end(), {"--scene", kScene, "--listen", "127.0.0.1:0", "--token", token,
                             "--summary-json", (dir_ / "view.json").string()});
  Child view("hvss-view", vargs, dir_ / "view.log", env_);
  ASSERT_TRUE(view.started());
  const auto port = view_port(view, 30s);
  ASSERT_TRUE(port) << view.log();
  using hvss::testing::http_get;
  using hvss::testing::WebSocket;

  // Without the token (or with a wrong one) nothing is served: 403, an empty body.
  for (const std::string path : {"/", "/index.html", "/app.js", "/three.min.js", "/stats.json",
                                 "/nothing", "/?token=wrong", "/app.js?token=s3cret-tokeX"}) {
    const auto r = http_get("127.0.0.1", *port, path);
    EXPECT_EQ(r.status, 403) << path << "\n" << r.headers;
    EXPECT_TRUE(r.body.empty()) << path;
  }
  EXPECT_EQ(http_get("127.0.0.1", *port, "/", "Cookie: hvss_token=wrong\r\n").status, 403);
  // With it: the page (which sets the cookie), and the files by cookie alone.
  const auto page = http_get("127.0.0.1", *port, "/?token=" + token);
  EXPECT_EQ(page.status, 200);
  EXPECT_NE(page.body.find("<canvas"), std::string::npos);
  EXPECT_NE(page.headers.find("hvss_token=" + token), std::string::npos);
  const auto three =
      http_get("127.0.0.1", *port, "/three.min.js", "Cookie: hvss_token=" + token + "\r\n");
  EXPECT_EQ(three.status, 200);
  EXPECT_GT(three.body.size(), 100000u);
  EXPECT_EQ(http_get("127.0.0.1", *port, "/../etc/passwd?token=" + token).status, 404);

  // Sockets: refused without the token or from another site's page.
  EXPECT_THROW(WebSocket("127.0.0.1", *port, "/ws"), std::runtime_error);
  EXPECT_THROW(WebSocket("127.0.0.1", *port, "/ws?token=wrong"), std::runtime_error);
  EXPECT_THROW(
      WebSocket("127.0.0.1", *port, "/ws?token=" + token, "Origin: http://example.org\r\n"),
      std::runtime_error);

  // Each malformed message closes its own socket (1008); a well-behaved one stays open and fed.
  WebSocket good("127.0.0.1", *port, "/ws?token=" + token);
  const auto hello = good.receive(10s);
  ASSERT_TRUE(hello && !hello->binary);
  EXPECT_EQ(json::parse(hello->data)["type"], "hello");
  good.send_text(R"({"ack":0})");  // well-formed (nothing was in flight): ignored
  int bad_sockets = 0;
  for (const auto& [binary, message] :
       std::vector<std::pair<bool, std::string>>{{false, "not json"},
                                                 {false, R"({"ack":-1})"},
                                                 {false, R"({"ack":1,"more":2})"},
                                                 {false, R"([1,2,3])"},
                                                 {false, R"({"seen":"x"})"},
                                                 {false, std::string(1000, 'x')},
                                                 {true, std::string("\x01\x02\x03\x04", 4)}}) {
    WebSocket bad("127.0.0.1", *port, "/ws?token=" + token);
    ASSERT_TRUE(bad.receive(10s)) << "hello";
    if (binary) {
      bad.send_binary(message);
    } else {
      bad.send_text(message);
    }
    const auto end = std::chrono::steady_clock::now() + 10s;
    while (!bad.closed() && std::chrono::steady_clock::now() < end) bad.receive(500ms);
    EXPECT_TRUE(bad.closed()) << message.substr(0, 40);
    EXPECT_EQ(bad.close_code(), 1008) << message.substr(0, 40);
    ++bad_sockets;
  }
  // The good socket still receives state messages afterwards.
  int states = 0;
  for (int i = 0; i < 20 && states < 3; ++i) {
    const auto m = good.receive(2s);
    ASSERT_TRUE(m) << "the well-behaved socket was closed too";
    if (m->binary) continue;
    const json j = json::parse(m->data);
    if (j["type"] != "state") continue;
    ++states;
    good.send_text(json{{"seen", j["n"]}}.dump());  // as the page does: the next one follows
  }
  EXPECT_EQ(states, 3);
  EXPECT_FALSE(good.closed());

  const auto figures = json::parse(http_get("127.0.0.1", *port, "/stats.json?token=" + token).body);
  EXPECT_EQ(figures["sockets_closed_malformed"], bad_sockets);
  EXPECT_EQ(figures["connections"], 1);
  view.signal(SIGINT);
  ASSERT_TRUE(exits_with(view, 0, 20s));
}

TEST_F(View, RefusesANonLoopbackAddressWithoutAToken) {
  // Exits before it listens or joins DDS.
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"--scene", kScene, "--listen", "0.0.0.0:0"},
           {"--scene", kScene, "--listen", "127.0.0.1:0", "--token", "short"},
           {"--scene", kScene, "--listen", "127.0.0.1:99999"},
           {"--scene", kScene, "--listen", "nowhere:80"}}) {
    Child view("hvss-view", args, dir_ / "refused.log", env_);
    EXPECT_TRUE(exits_with(view, 2, 10s)) << args[3];
  }
  Child view("hvss-view", {"--scene", kScene, "--listen", "0.0.0.0:0"}, dir_ / "refused.log", env_);
  ASSERT_TRUE(exits_with(view, 2, 10s));
  EXPECT_NE(view.log().find("--token"), std::string::npos) << view.log();
}

}  // namespace
