// hvss-mesh-bandwidth: what one observer receives for the mesh stream (docs/PERFORMANCE.md):
// MeshDeltas at --rate Hz of simulated time (with a keyframe every --keyframe-interval s) versus
// sending the full mesh (a MeshKeyframe of every object) at the same rate.
//
// The server's own code path, without DDS: the scene's Simulation runs the press_tumour path
// offline (the tool follows the path exactly, as in `hvss-server --offline`), and at each mesh
// event every object's positions go through the server's encoder (common/transport/mesh_codec.h,
// the networked server's scale and threshold) and the transport's payload encoder (codec.h,
// version stamp included), so the byte counts are the exact protobuf payloads a Writer would
// send. The DDS wire adds per sample the envelope (seat, seq, stamp, kind, length: 28 B of CDR)
// and RTPS/UDP/IP headers (~90 B; a keyframe is fragmented into ~1.3 KB DATA_FRAGs with ~60 B
// each); they are reported as an estimate, separately.
//
// Deterministic (a fixed scene and path): the byte figures do not depend on the machine; only
// the run time does. --csv writes one row per mesh event.

#include "common/cli/command_line.h"
#include "common/scene/method_names.h"
#include "common/scene/scene_loader.h"
#include "common/scene/scene_meshes.h"
#include "common/stats/percentile.h"
#include "common/transport/codec.h"
#include "common/transport/mesh_codec.h"
#include "server/loop/press_path.h"
#include "server/loop/simulation.h"
#include "server/scene/tissue_scene.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

namespace {

// Estimated DDS wire overhead per sample and per fragment (see the header comment).
constexpr double kEnvelopeBytes = 28;
constexpr double kSampleHeaderBytes = 90;
constexpr double kFragmentBytes = 1300;
constexpr double kFragmentHeaderBytes = 60;

double wire_bytes(std::size_t payload) {
  const double p = static_cast<double>(payload) + kEnvelopeBytes;
  if (p <= kFragmentBytes) return p + kSampleHeaderBytes;
  return p + std::ceil(p / kFragmentBytes) * kFragmentHeaderBytes + kSampleHeaderBytes;
}

void flatten(const hvss::scene::TissueScene& tissue, int body, std::vector<double>& out) {
  const auto all = tissue.model.positions();
  const int first = tissue.model.node_offset(body), count = tissue.model.node_count(body);
  out.resize(3 * static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    for (int c = 0; c < 3; ++c) out[3 * static_cast<std::size_t>(i) + c] = all[first + i][c];
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hvss-mesh-bandwidth: mesh delta bandwidth per observer vs the full mesh",
               "hvss-mesh-bandwidth"};
  std::string scene_file = std::string(HVSS_SOURCE_DIR) + "/scenes/kidney_tumor.pbtxt";
  std::string deformation, force, csv_file, log_level = "warn";
  double rate = 60, keyframe_interval = 1.0, scale = 1e-6, threshold = 1e-5;
  app.add_option("--scene", scene_file, "Scene file")->capture_default_str();
  app.add_option("--deformation", deformation, "Override the scene's deformation method")
      ->check(CLI::IsMember(hvss::scene::deformation_methods()));
  app.add_option("--force", force, "Override the scene's force-feedback method")
      ->check(CLI::IsMember(hvss::scene::force_methods()));
  app.add_option("--rate", rate, "Mesh events per simulated second")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--keyframe-interval", keyframe_interval, "s between keyframes (0: only at start)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--scale", scale, "Delta quantization step, m")->capture_default_str();
  app.add_option("--threshold", threshold, "Smallest vertex change sent, m")->capture_default_str();
  app.add_option("--csv", csv_file, "One row per mesh event");
  hvss::cli::add_log_level(app, log_level);
  if (auto code = hvss::cli::parse(app, argc, argv, log_level)) return *code;

  try {
    auto scene = hvss::scene::load_scene(scene_file);
    hvss::scene::override_methods(scene, deformation, force);
    const auto meshes = hvss::scene::load_scene_meshes(scene);
    auto tissue = hvss::scene::build_tissue_scene(scene, meshes);
    const auto path = hvss::loop::press_tumour_path(tissue);
    hvss::loop::Simulation sim(scene, std::move(tissue));
    const double server_hz = scene.timing().server_rate_hz();
    const int bodies = sim.tissue().model.body_count();

    std::vector<hvss::transport::MeshDeltaEncoder> encoders(
        static_cast<std::size_t>(bodies), hvss::transport::MeshDeltaEncoder(scale, threshold));
    std::vector<std::vector<double>> positions(static_cast<std::size_t>(bodies));
    hvss::v1::MeshKeyframe kf;
    hvss::v1::MeshDelta delta;
    std::string payload;
    std::size_t vertices = 0, full_bytes = 0;
    double full_wire = 0;
    auto keyframe_all = [&](uint64_t step) {
      std::size_t bytes = 0;
      double wire = 0;
      for (int b = 0; b < bodies; ++b) {
        flatten(sim.tissue(), b, positions[b]);
        hvss::transport::make_keyframe(static_cast<uint32_t>(b), sim.tissue().model.body_name(b),
                                       step, positions[b], kf);
        encoders[b].reset(kf);
        hvss::transport::encode_payload(kf, payload);
        bytes += payload.size();
        wire += wire_bytes(payload.size());
      }
      return std::pair{bytes, wire};
    };
    std::tie(full_bytes, full_wire) = keyframe_all(0);
    for (int b = 0; b < bodies; ++b) vertices += positions[b].size() / 3;

    std::optional<std::ofstream> csv;
    if (!csv_file.empty()) {
      csv.emplace(csv_file);
      *csv << "time_s,contact,kind,changed_vertices,payload_bytes,wire_bytes_est\n";
    }

    const auto steps = static_cast<uint64_t>(std::llround(path.duration() * server_hz));
    uint64_t mesh_k = 1, key_k = 1;
    auto event = [&](uint64_t k, double hz) {
      return static_cast<uint64_t>(std::llround(static_cast<double>(k) * server_hz / hz));
    };
    std::vector<double> delta_bytes, delta_changed, contact_delta_bytes;
    double delta_wire = 0, key_wire = 0;
    std::size_t delta_total = 0, key_total = 0, events = 0, keyframes = 0;
    bool contact_any = false;
    for (uint64_t step = 1; step <= steps; ++step) {
      const auto r = sim.step(path.position(static_cast<double>(step) / server_hz));
      contact_any |= r.contact;
      const bool key = keyframe_interval > 0 && step >= event(key_k, 1.0 / keyframe_interval);
      if (key) ++key_k;
      if (step < event(mesh_k, rate) && !key) continue;
      if (step >= event(mesh_k, rate)) ++mesh_k;
      ++events;
      if (key) {
        const auto [bytes, wire] = keyframe_all(step);
        key_total += bytes;
        key_wire += wire;
        ++keyframes;
        if (csv)
          *csv << fmt::format("{},{},keyframe,{},{},{}\n", r.time, r.contact, vertices, bytes,
                              wire);
        continue;
      }
      std::size_t bytes = 0, changed = 0;
      double wire = 0;
      for (int b = 0; b < bodies; ++b) {
        flatten(sim.tissue(), b, positions[b]);
        if (!encoders[b].encode(step, positions[b], delta)) {
          throw std::runtime_error("a displacement overflowed a delta");
        }
        hvss::transport::encode_payload(delta, payload);
        bytes += payload.size();
        wire += wire_bytes(payload.size());
        changed += static_cast<std::size_t>(delta.indices_size());
      }
      delta_bytes.push_back(static_cast<double>(bytes));
      delta_changed.push_back(static_cast<double>(changed));
      if (r.contact) contact_delta_bytes.push_back(static_cast<double>(bytes));
      delta_total += bytes;
      delta_wire += wire;
      if (csv)
        *csv << fmt::format("{},{},delta,{},{},{}\n", r.time, r.contact, changed, bytes, wire);
    }
    const double seconds = static_cast<double>(steps) / server_hz;
    const double ev_rate = static_cast<double>(events) / seconds;
    auto pct = [](const std::vector<double>& v, double p) { return hvss::stats::percentile(v, p); };
    const double stream_bps = static_cast<double>(delta_total + key_total) / seconds;
    const double stream_wire_bps = (delta_wire + key_wire) / seconds;
    const double full_bps = static_cast<double>(full_bytes) * ev_rate;
    const double full_wire_bps = full_wire * ev_rate;
    fmt::print(
        "scene {} ({} objects, {} vertices), deformation {}, force {}, press_tumour path {:.2f} s "
        "({} server steps, contact: {})\n",
        scene.name(), bodies, vertices, sim.deformation_name(), sim.force_name(), seconds, steps,
        contact_any ? "yes" : "no");
    fmt::print(
        "mesh events {:.1f} Hz ({} deltas, {} keyframe events), scale {} m, threshold {} m\n",
        ev_rate, delta_bytes.size(), keyframes, scale, threshold);
    fmt::print("full mesh (one keyframe per object): {} B payload, {:.0f} B on the wire (est.)\n",
               full_bytes, full_wire);
    fmt::print(
        "delta event (all objects): payload median {:.0f} B, p99 {:.0f} B, max {:.0f} B; changed "
        "vertices median {:.0f}, max {:.0f}; in contact median {:.0f} B\n",
        pct(delta_bytes, 0.5), pct(delta_bytes, 0.99),
        delta_bytes.empty() ? 0.0 : *std::max_element(delta_bytes.begin(), delta_bytes.end()),
        pct(delta_changed, 0.5),
        delta_changed.empty() ? 0.0 : *std::max_element(delta_changed.begin(), delta_changed.end()),
        pct(contact_delta_bytes, 0.5));
    fmt::print(
        "per observer: deltas + keyframes {:.1f} kB/s payload ({:.1f} kB/s wire est.; deltas "
        "alone {:.1f} kB/s) vs full mesh at the same rate {:.1f} kB/s ({:.1f} kB/s wire est.): "
        "x{:.1f} less payload\n",
        stream_bps * 1e-3, stream_wire_bps * 1e-3,
        static_cast<double>(delta_total) / seconds * 1e-3, full_bps * 1e-3, full_wire_bps * 1e-3,
        full_bps / std::max(stream_bps, 1.0));
    return 0;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}
