#pragma once
// hvss-observe's run: follows a session with no device (docs/MULTISEAT.md). It subscribes to the
// session's MeshKeyframe / MeshDelta / SessionStatus (client/network/mesh_receiver.h: a late joiner
// gets the transient-local keyframe of every object, then applies the deltas made from it), logs
// one status line per second, and optionally saves ParaView frames (pvd_series.h) at a fixed
// wall-clock rate and a PNG of the last state (snapshot_renderer.h).
//
// It ends on the stop flag (SIGINT/SIGTERM), after duration_s, or - with until_server_stops - once
// the server has said SESSION_STOPPING and every object it named is in sync at the announced final
// step. Whatever ended it, if the server is stopping it waits up to final_wait_s for that final
// step, so the last frame and the PNG show the server's final mesh within the codec's bound.

#include "client/network/mesh_receiver.h"
#include "client/observe/pvd_series.h"
#include "client/observe/scene_topology.h"
#include "common/transport/dds_config.h"

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

namespace hvss::observe {

struct ObserverOptions {
  uint32_t domain = 0;
  std::string session = "hvss";
  transport::DdsConfigOptions dds;  // e.g. the --security fragment
  double duration_s = 0;            // 0: no limit
  bool until_server_stops = false;
  double final_wait_s = 5.0;
  // Frames and PNG need the topology (--scene); without it only the status lines and counts.
  std::filesystem::path pvd_dir;  // empty: no series
  double pvd_rate_hz = 10.0;
  PvdCells pvd_cells = PvdCells::kVolume;
  std::filesystem::path png;  // empty: no snapshot
  std::filesystem::path png_script;
};

struct ObserverSummary {
  client::MeshSubscriberSnapshot last;  // at the end
  bool at_final_step = false;           // `last` is the server's final mesh
  bool saw_server = false;              // a SessionStatus arrived
  bool stopped_by_signal = false;
  double elapsed_s = 0;
  std::size_t pvd_frames = 0;
  std::size_t skipped_frames = 0;  // frame times at which an object was out of sync or missing
  std::optional<std::filesystem::path> pvd_file;
};

// Throws std::runtime_error on DDS set-up failure (e.g. security refused the participant), on a
// topology that does not fit what the server sends, and when the PNG cannot be made.
ObserverSummary run_observer(const ObserverOptions& options, const SceneTopology* topology,
                             const std::atomic<bool>& stop);

}  // namespace hvss::observe
