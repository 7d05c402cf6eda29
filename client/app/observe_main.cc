// hvss-observe: follows a session with no device (client/observe/observer.h).
//   --domain N --session NAME      the session (DDS partition) to follow; loopback DDS unless
//                                  CYCLONEDDS_URI names a config (common/transport/dds_config.h)
//   --security DIR                 DDS Security with this participant's certificates and signed
//                                  documents (common/transport/security_config.h)
//   --duration S, --until-server-stops
//                                  when to end (also SIGINT/SIGTERM)
//   --scene FILE                   the server's scene file: the objects' topology, which the wire
//                                  does not carry; needed by --pvd and --png
//   --pvd DIR [--pvd-rate HZ] [--pvd-cells volume|surface]
//                                  ParaView time series: DIR/session.pvd + one .vtu per object
//                                  per frame
//   --png FILE [--png-script PY]   PNG of the last state (bench/plots/render_snapshot.py)
//   --mesh-out FILE, --summary-json FILE
//                                  the reconstruction (same JSON as hvss-client --mesh-out) and
//                                  the receiver's counts
// Exit codes: 0 done, 1 error (said why), 2 bad command line.

#include "client/network/mesh_json.h"
#include "client/observe/observer.h"
#include "client/observe/scene_topology.h"
#include "common/cli/command_line.h"
#include "common/cli/json_file.h"
#include "common/cli/signal_stop.h"
#include "common/transport/security_config.h"

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include <atomic>
#include <optional>

int main(int argc, char** argv) {
  CLI::App app{"hvss-observe: follow a session (no device), save it as a ParaView series or PNG",
               "hvss-observe"};
  hvss::observe::ObserverOptions opt;
  std::string log_level = "info", scene_file, pvd_dir, png, png_script, security_dir,
              cells = "volume";
  std::string mesh_out, summary_file;
  app.add_option("--domain", opt.domain, "DDS domain id")->capture_default_str();
  app.add_option("--session", opt.session, "Session name (the DDS partition)")
      ->capture_default_str();
  app.add_option("--security", security_dir,
                 "DDS Security: folder with identity_ca.pem, cert.pem, key.pem, "
                 "permissions_ca.pem, governance.p7s, permissions.p7s (docs/SECURITY.md)");
  app.add_option("--duration", opt.duration_s, "Run time, s (0: until a signal)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_flag("--until-server-stops", opt.until_server_stops,
               "End when the server has stopped and its final mesh has arrived");
  app.add_option("--final-wait", opt.final_wait_s,
                 "At the end, wait up to this long (s) for a stopping server's final mesh")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--scene", scene_file,
                 "The server's scene file (topology for --pvd and --png; checked against what "
                 "the server sends)");
  app.add_option("--pvd", pvd_dir, "Write a ParaView time series into this folder");
  app.add_option("--pvd-rate", opt.pvd_rate_hz, "Frames per second of wall time for --pvd")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--pvd-cells", cells, "Cells of the .vtu files: volume (tetrahedra) or surface")
      ->check(CLI::IsMember({"volume", "surface"}))
      ->capture_default_str();
  app.add_option("--png", png, "Render the last state to this PNG (/usr/bin/python3, matplotlib)");
  app.add_option("--png-script", png_script,
                 "The renderer (default: the source tree's bench/plots/render_snapshot.py)");
  app.add_option("--mesh-out", mesh_out, "Write the reconstructed meshes (JSON) at the end");
  app.add_option("--summary-json", summary_file, "Write a JSON summary at the end");
  hvss::cli::add_log_level(app, log_level);
  if (auto code = hvss::cli::parse(app, argc, argv, log_level)) return *code;
  if ((!pvd_dir.empty() || !png.empty()) && scene_file.empty()) {
    spdlog::error("--pvd and --png need --scene FILE: the wire carries positions, not topology");
    return hvss::cli::kUsageError;
  }
  opt.pvd_dir = pvd_dir;
  opt.pvd_cells =
      cells == "surface" ? hvss::observe::PvdCells::kSurface : hvss::observe::PvdCells::kVolume;
  opt.png = png;
  opt.png_script = png_script;

  std::atomic<bool> stop{false};
  const hvss::cli::SignalStop signal_stop(stop);  // first: before any DDS thread exists

  try {
    if (!security_dir.empty())
      opt.dds.extra_xml = hvss::transport::security_config_xml(security_dir);
    std::optional<hvss::observe::SceneTopology> topology;
    if (!scene_file.empty()) topology = hvss::observe::load_scene_topology(scene_file);
    const auto s = hvss::observe::run_observer(opt, topology ? &*topology : nullptr, stop);
    if (!s.saw_server) spdlog::warn("no server was seen on session '{}'", opt.session);
    if (s.saw_server && topology && s.last.scene != topology->scene_name) {
      spdlog::warn("the server runs scene '{}', --scene is '{}'", s.last.scene,
                   topology->scene_name);
    }
    spdlog::info(
        "{} keyframes and {} deltas applied, {} deltas rejected, {} resyncs, server step "
        "{}{}, {} frames saved",
        s.last.stats.keyframes_applied, s.last.stats.deltas_applied,
        s.last.stats.deltas_rejected_total(), s.last.stats.resyncs, s.last.server_step,
        s.at_final_step ? " (final)" : "", s.pvd_frames);
    if (!mesh_out.empty())
      hvss::cli::write_json(mesh_out, hvss::client::mesh_positions_json(s.last, s.at_final_step));
    if (!summary_file.empty()) {
      hvss::cli::write_json(
          summary_file,
          {{"domain", opt.domain},
           {"session", opt.session},
           {"security", !security_dir.empty()},
           {"saw_server", s.saw_server},
           {"scene", s.last.scene},
           {"elapsed_s", s.elapsed_s},
           {"stopped_by_signal", s.stopped_by_signal},
           {"mesh", hvss::client::mesh_stats_json(s.last, s.at_final_step)},
           {"pvd", s.pvd_file ? nlohmann::json(s.pvd_file->string()) : nlohmann::json()},
           {"pvd_frames", s.pvd_frames},
           {"skipped_frames", s.skipped_frames},
           {"png", png.empty() ? nlohmann::json() : nlohmann::json(png)}});
    }
    return 0;
  } catch (const std::exception& e) {
    spdlog::error("{}", security_dir.empty() ? std::string(e.what())
                                             : hvss::transport::security_refusal(e.what()));
    return 1;
  }
}
