// hvss-view: a live view of a session in the browser (docs/VIEW.md). Joins the session as
// hvss-observe does (session_feed.h) and serves one page over HTTP + WebSocket (web_server.h).
//   --domain N --session NAME      the session; loopback DDS unless CYCLONEDDS_URI names a config
//   --security DIR                 DDS Security (common/transport/security_config.h)
//   --scene FILE                   the server's scene file: topology, rest positions, tool size
//   --listen HOST:PORT             default 127.0.0.1:8080; off loopback --token is required
//   --token T                      every page, file and socket request must carry it
//   --duration S                   when to end (0: at SIGINT/SIGTERM)
//   --nice N                       its CPU priority below the session's (default 10): on a
//                                  machine it shares with the server, the server comes first
//   --summary-json FILE            the viewer's figures at the end
// Exit codes: 0 done, 1 error (said why), 2 bad command line.

#include "client/observe/scene_topology.h"
#include "client/view/page_assets.h"
#include "client/view/session_feed.h"
#include "client/view/view_options.h"
#include "client/view/web_server.h"
#include "common/cli/command_line.h"
#include "common/cli/json_file.h"
#include "common/cli/signal_stop.h"
#include "common/transport/clock.h"
#include "common/transport/participant.h"
#include "common/transport/security_config.h"
#include "server/scene/scene_loader.h"

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include <sys/resource.h>

#include <atomic>
#include <iostream>

#ifndef HVSS_VIEW_PAGE_DIR
#define HVSS_VIEW_PAGE_DIR "client/view/page"
#endif

namespace {

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-6;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hvss-view: a live view of a session in the browser (HTTP + WebSocket)",
               "hvss-view"};
  uint32_t domain = 0;
  std::string session = "hvss", scene_file, listen = "127.0.0.1:8080", token, security_dir;
  std::string page_dir = HVSS_VIEW_PAGE_DIR, three_dir = "/usr/share/javascript/three";
  std::string summary_file, log_level = "info";
  double duration_s = 0, state_rate_hz = 30, colour_max_mm = 3;
  std::size_t max_viewers = 64;
  int nice_level = 10;
  app.add_option("--domain", domain, "DDS domain id")->capture_default_str();
  app.add_option("--session", session, "Session name (the DDS partition)")->capture_default_str();
  app.add_option("--security", security_dir,
                 "DDS Security: folder with the participant's certificates and signed documents "
                 "(docs/SECURITY.md)");
  app.add_option("--scene", scene_file,
                 "The server's scene file (surface triangles, rest positions, tool radius)")
      ->required();
  app.add_option("--listen", listen,
                 "HOST:PORT to serve the page on (port 0: any free one); a non-loopback HOST "
                 "needs --token")
      ->capture_default_str();
  app.add_option("--token", token,
                 "Secret every request must carry (?token=T, or the cookie the page sets)");
  app.add_option("--duration", duration_s, "Run time, s (0: until SIGINT/SIGTERM)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--state-rate", state_rate_hz,
                 "Session panel, tool pose and force messages per second per page")
      ->check(CLI::Range(1.0, 240.0))
      ->capture_default_str();
  app.add_option("--max-viewers", max_viewers, "Open page sockets at most")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  app.add_option("--colour-max-mm", colour_max_mm,
                 "Displacement shown with the top of the colour scale, mm")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--page-dir", page_dir, "The page's files (index.html, app.js, style.css)")
      ->capture_default_str();
  app.add_option("--three-dir", three_dir, "Debian's three.js (libjs-three)")
      ->capture_default_str();
  app.add_option(
         "--nice", nice_level,
         "Run this much below normal CPU priority (0-19; the server and clients come first)")
      ->check(CLI::Range(0, 19))
      ->capture_default_str();
  app.add_option("--summary-json", summary_file, "Write the viewer's figures at the end");
  hvss::cli::add_log_level(app, log_level);
  if (auto code = hvss::cli::parse(app, argc, argv, log_level)) return *code;

  hvss::view::WebServerOptions web;
  web.token = token;
  web.state_rate_hz = state_rate_hz;
  web.max_connections = max_viewers;
  try {
    web.listen = hvss::view::parse_listen(listen);
  } catch (const std::invalid_argument& e) {
    std::cerr << "hvss-view: " << e.what() << "\n";
    return hvss::cli::kUsageError;
  }
  if (!token.empty()) {
    if (const auto why = hvss::view::token_problem(token)) {
      std::cerr << "hvss-view: " << *why << "\n";
      return hvss::cli::kUsageError;
    }
  } else if (!hvss::view::is_loopback(web.listen.host)) {
    std::cerr << "hvss-view: --listen " << listen
              << " is not a loopback address: give --token so that only those who have it can "
                 "watch\n";
    return hvss::cli::kUsageError;
  }

  // Before any thread exists: every thread (DDS's, libwebsockets') inherits the priority.
  if (nice_level > 0 && setpriority(PRIO_PROCESS, 0, nice_level) != 0)
    spdlog::warn("hvss-view: cannot lower its priority (--nice {})", nice_level);
  std::atomic<bool> stop{false};
  const hvss::cli::SignalStop signal_stop(stop);  // first: before any DDS or lws thread exists

  try {
    const auto scene = hvss::scene::load_scene(scene_file);
    const auto topology = hvss::observe::load_scene_topology(scene_file);
    const auto assets = hvss::view::PageAssets::load(page_dir, three_dir);
    hvss::transport::DdsConfigOptions dds;
    if (!security_dir.empty()) dds.extra_xml = hvss::transport::security_config_xml(security_dir);
    const hvss::transport::Domain dds_domain(domain, dds);
    const hvss::transport::Participant participant(dds_domain, session);

    hvss::view::SessionModelOptions model;
    model.session = session;
    model.tool_radius_m = scene.tool().radius();
    model.colour_max_m = colour_max_mm * 1e-3;
    hvss::view::Wakeup wakeup;
    const hvss::view::SessionFeed feed(participant, topology, model,
                                       [&wakeup] { wakeup.notify(); });
    hvss::view::WebServer server(web, assets, feed, wakeup);
    const std::string host = web.listen.host.find(':') != std::string::npos
                                 ? "[" + web.listen.host + "]"
                                 : web.listen.host;
    const std::string url = "http://" + host + ":" + std::to_string(server.port()) + "/" +
                            (token.empty() ? std::string() : "?token=" + token);
    spdlog::info("hvss-view: domain {} session '{}' (DDS config: {}), scene '{}'", domain, session,
                 hvss::transport::to_string(dds_domain.config_source()), topology.scene_name);
    spdlog::info("hvss-view: open {}", url);

    const int64_t t0 = hvss::transport::monotonic_ns();
    const double cpu0 = cpu_seconds();
    server.run(stop, duration_s);
    const double elapsed_s = static_cast<double>(hvss::transport::monotonic_ns() - t0) * 1e-9;
    const double cpu_s = cpu_seconds() - cpu0;
    const auto s = server.stats();
    spdlog::info(
        "hvss-view: {:.1f} s, {} sockets (peak {}), {} mesh and {} state messages, {:.1f} MB "
        "sent, step -> page median {:.1f} ms, CPU {:.2f} s ({:.1f} %)",
        elapsed_s, s.sockets_opened, s.peak_connections, s.mesh_messages, s.state_messages,
        static_cast<double>(s.bytes_sent) * 1e-6, s.latency_ms_median, cpu_s,
        elapsed_s > 0 ? 100 * cpu_s / elapsed_s : 0.0);
    if (!summary_file.empty()) {
      nlohmann::json j = hvss::view::figures_json(s, feed);
      j.update({{"domain", domain},
                {"session", session},
                {"url", url},
                {"port", server.port()},
                {"elapsed_s", elapsed_s},
                {"cpu_s", cpu_s},
                {"stopped_by_signal", stop.load()}});
      hvss::cli::write_json(summary_file, j);
    }
    return 0;
  } catch (const std::exception& e) {
    spdlog::error("{}", security_dir.empty() ? std::string(e.what())
                                             : hvss::transport::security_refusal(e.what()));
    return 1;
  }
}
