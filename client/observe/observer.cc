#include "client/observe/observer.h"

#include "client/observe/snapshot_renderer.h"
#include "common/transport/participant.h"

#include <spdlog/spdlog.h>

#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <thread>

namespace hvss::observe {
namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

const char* state_name(const std::optional<v1::SessionState>& s) {
  if (!s) return "not seen yet";
  switch (*s) {
    case v1::SESSION_STARTING:
      return "starting";
    case v1::SESSION_RUNNING:
      return "running";
    case v1::SESSION_PAUSED:
      return "paused";
    case v1::SESSION_STOPPING:
      return "stopping";
    default:
      return "unspecified";
  }
}

std::chrono::milliseconds ms(double s) {
  return std::chrono::milliseconds(std::llround(std::max(0.0, s) * 1e3));
}

// The objects of a snapshot as one frame, ordered by object id, or nullopt when the snapshot is
// not one consistent state: an object out of sync (waiting for a keyframe) or objects at different
// steps (a delta of one object arrived, the other's not yet). Throws on a topology mismatch.
std::optional<std::vector<FrameObject>> frame_of(const client::MeshSubscriberSnapshot& s,
                                                 const SceneTopology& topology) {
  if (s.meshes.empty()) return std::nullopt;
  std::vector<const client::ReceivedMesh*> order;
  for (const auto& m : s.meshes) order.push_back(&m);
  std::sort(order.begin(), order.end(),
            [](const auto* a, const auto* b) { return a->object_id < b->object_id; });
  std::vector<FrameObject> out;
  for (const auto* m : order) {
    if (!m->in_sync || m->step != order.front()->step) return std::nullopt;
    if (const auto why = topology_mismatch(topology, *m)) throw std::runtime_error(*why);
    out.push_back({topology.find(m->object), m->positions});
  }
  return out;
}

class Observer {
 public:
  Observer(const ObserverOptions& options, const SceneTopology* topology)
      : options_(options),
        topology_(topology),
        domain_(options.domain, options.dds),
        participant_(domain_, options.session),
        meshes_(participant_) {
    if (!options.pvd_dir.empty()) series_.emplace(options.pvd_dir, options.pvd_cells);
  }

  ObserverSummary run(const std::atomic<bool>& stop) {
    spdlog::info("observing: domain {} session '{}' (DDS config: {}){}{}", options_.domain,
                 options_.session, transport::to_string(domain_.config_source()),
                 series_ ? fmt::format(", ParaView series {} at {} Hz",
                                       series_->pvd_path().string(), options_.pvd_rate_hz)
                         : std::string(),
                 options_.png.empty() ? std::string() : ", PNG " + options_.png.string());
    ObserverSummary out;
    const auto t0 = Clock::now();
    const auto end =
        options_.duration_s > 0 ? t0 + ms(options_.duration_s) : Clock::time_point::max();
    const auto frame_period = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(options_.pvd_rate_hz > 0 ? 1.0 / options_.pvd_rate_hz : 1.0));
    auto next_frame = t0;
    auto next_status = t0 + 1s;
    client::MeshSubscriberSnapshot before;
    auto before_time = t0;
    for (;;) {
      if (stop.load(std::memory_order_relaxed)) {
        out.stopped_by_signal = true;
        spdlog::info("signal: stopping");
        break;
      }
      const auto now = Clock::now();
      if (now >= end) break;
      if (options_.until_server_stops) {
        // Doubles as this loop's 50 ms sleep.
        if (meshes_.wait_for_final_step(50ms)) {
          spdlog::info("the server stopped and its final mesh arrived");
          break;
        }
      } else {
        std::this_thread::sleep_for(50ms);
      }
      if (series_ && Clock::now() >= next_frame) {
        if (save_frame(meshes_.snapshot())) {
          next_frame += frame_period;
          // Behind by more than a period (slow disk, loaded machine): no burst of equal frames.
          if (next_frame < Clock::now()) next_frame = Clock::now() + frame_period;
        }
      }
      if (Clock::now() >= next_status) {
        const auto s = meshes_.snapshot();
        const auto t = Clock::now();
        log_status(s, before, std::chrono::duration<double>(t - before_time).count());
        before = s;
        before_time = t;
        next_status += 1s;
      }
    }

    // The server is stopping: its last delta and the final step may still be in flight.
    auto s = meshes_.snapshot();
    bool final_step = meshes_.wait_for_final_step(0ms);
    if (!final_step && s.server_state == v1::SESSION_STOPPING) {
      final_step = meshes_.wait_for_final_step(ms(options_.final_wait_s));
      s = meshes_.snapshot();
    }
    if (series_) save_frame(s);
    out.last = std::move(s);
    out.at_final_step = final_step;
    out.saw_server = out.last.server_state.has_value();
    out.elapsed_s = std::chrono::duration<double>(Clock::now() - t0).count();
    out.pvd_frames = series_ ? series_->frames() : 0;
    out.skipped_frames = skipped_frames_;
    if (series_) out.pvd_file = series_->pvd_path();
    if (!options_.png.empty()) render(out);
    return out;
  }

 private:
  // A frame when the snapshot is consistent and newer than the last one saved; true when the
  // frame slot is used up (saved, or nothing new to save).
  bool save_frame(const client::MeshSubscriberSnapshot& s) {
    if (!topology_ || s.server_rate_hz <= 0) return false;
    const auto frame = frame_of(s, *topology_);
    if (!frame) {
      ++skipped_frames_;
      return false;
    }
    const uint64_t step = s.meshes.front().step;
    if (saved_step_ && *saved_step_ == step) return true;
    series_->add_frame(static_cast<double>(step) / s.server_rate_hz, *frame);
    saved_step_ = step;
    return true;
  }

  void render(const ObserverSummary& out) {
    if (!topology_) throw std::runtime_error("--png needs --scene (the objects' topology)");
    SnapshotRequest req;
    req.png = options_.png;
    req.script = options_.png_script;
    const uint64_t step = out.last.meshes.empty() ? 0 : out.last.meshes.front().step;
    req.title = fmt::format("{} / {}: step {}{}", out.last.scene, options_.session, step,
                            out.last.server_rate_hz > 0
                                ? fmt::format(" ({:.2f} s)", step / out.last.server_rate_hz)
                                : std::string());
    // The series' last frame is the final state when it was saved from `out.last`; otherwise
    // (no --pvd) the state goes through a one-frame series in a temporary folder.
    std::optional<std::filesystem::path> tmp;
    if (series_ && saved_step_ && *saved_step_ == step) {
      req.vtu_files = series_->last_frame_files();
    } else {
      const auto frame = frame_of(out.last, *topology_);
      if (!frame) {
        throw std::runtime_error("--png: no consistent mesh received (" +
                                 std::to_string(out.last.meshes.size()) + " objects)");
      }
      tmp = std::filesystem::temp_directory_path() / ("hvss-observe-" + std::to_string(getpid()));
      PvdSeries one(*tmp, PvdCells::kSurface, "snapshot");
      one.add_frame(0, *frame);
      req.vtu_files = one.last_frame_files();
    }
    try {
      render_snapshot(req);
    } catch (...) {
      if (tmp) std::filesystem::remove_all(*tmp);
      throw;
    }
    if (tmp) std::filesystem::remove_all(*tmp);
    spdlog::info("PNG snapshot: {}", options_.png.string());
  }

  void log_status(const client::MeshSubscriberSnapshot& s, const client::MeshSubscriberSnapshot& b,
                  double dt) {
    std::size_t in_sync = 0;
    for (const auto& m : s.meshes) in_sync += m.in_sync ? 1 : 0;
    const double deltas_per_s =
        dt > 0 ? static_cast<double>(s.stats.deltas_applied - b.stats.deltas_applied) / dt : 0.0;
    const double kbytes_per_s =
        dt > 0 ? static_cast<double>(s.payload_bytes - b.payload_bytes) / dt * 1e-3 : 0.0;
    spdlog::info(
        "server {} at step {}, {}/{} seats connected: {}/{} objects in sync, {} keyframes and {} "
        "deltas applied ({:.1f} "
        "deltas/s, {:.1f} kB/s), {} rejected, {} resyncs, {} transport drops{}",
        state_name(s.server_state), s.server_step, s.seats_connected, s.seats, in_sync,
        s.meshes.size(), s.stats.keyframes_applied, s.stats.deltas_applied, deltas_per_s,
        kbytes_per_s, s.stats.deltas_rejected_total(), s.stats.resyncs,
        s.keyframe_drops.total() + s.delta_drops.total(),
        series_ ? fmt::format(", {} frames saved", series_->frames()) : std::string());
  }

  const ObserverOptions& options_;
  const SceneTopology* topology_;
  transport::Domain domain_;
  transport::Participant participant_;
  client::MeshSubscriber meshes_;
  std::optional<PvdSeries> series_;
  std::optional<uint64_t> saved_step_;
  std::size_t skipped_frames_ = 0;
};

}  // namespace

ObserverSummary run_observer(const ObserverOptions& options, const SceneTopology* topology,
                             const std::atomic<bool>& stop) {
  if ((!options.pvd_dir.empty() || !options.png.empty()) && !topology) {
    throw std::runtime_error("--pvd and --png need --scene (the wire carries no topology)");
  }
  Observer observer(options, topology);
  return observer.run(stop);
}

}  // namespace hvss::observe
