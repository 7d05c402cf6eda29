#pragma once
// What hvss-view shows of a session (docs/VIEW.md), as plain state without DDS or threads: the
// deformable objects rebuilt from keyframes and deltas (client/network/mesh_receiver.h, the same
// rule hvss-observe follows), the session status, and every seat's newest ToolCommand and Feedback
// with a bounded history of its forces. SessionFeed (session_feed.h) feeds it from DDS under a
// mutex; the web server reads it through the same mutex.
//
// It also writes the page protocol's messages for one connection at a time. A Cursor says what
// that connection already has, so a connection that is slow to take messages gets fewer, larger
// ones (latest-state coalescing) and never a queue:
//  * hello (JSON text): the scene's topology (surface triangles, rest positions) and the session's
//    generation. Sent first, and again whenever the generation changes: a new server incarnation
//    on the session (its steps start again) resets what the page shows;
//  * mesh (binary, little endian): per object, the vertices that changed since the connection's
//    last mesh message, as absolute float32 positions, so one message stands for any number of
//    deltas (an object whose step advanced with no vertex changed has a block of none). Header: u32
//    type = 1, u32 blocks, f64 step; each block: u32 object (index in hello), u32 count, f64 step,
//    u32 index[count], f32 xyz[3 * count];
//  * state (JSON text, numbered): the session panel, the seats (pose, forces, driver, round trip)
//    and the force samples the connection has not had yet, at most kMaxSamplesPerMessage per series
//    (older ones are skipped: the page's plot shows fewer points, the viewer holds nothing back).
// Vertex changes are tracked by a version per vertex (the object's change counter when the vertex
// last moved), so building a mesh message is one pass over the object's vertices.

#include "client/network/mesh_receiver.h"
#include "client/observe/scene_topology.h"
#include "hvss/v1/wire.pb.h"

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace hvss::view {

inline constexpr uint32_t kMeshMessageType = 1;
inline constexpr std::size_t kMaxSamplesPerMessage = 256;

struct SessionModelOptions {
  std::string session = "hvss";  // the DDS partition, for the page's title
  double tool_radius_m = 0.005;  // the scene's tool (every seat's tool is a copy)
  double colour_max_m = 0.005;   // displacement shown with the colour scale's top
  // A session with no message from its server for this long is "gone" (SessionStatus comes
  // every second).
  double gone_after_s = 3.0;
  // Client force samples are kept at most this often (device time): the page plots them.
  double client_sample_period_s = 0.004;
  std::size_t samples_kept = 4096;  // per seat and series
};

// What one connection already has (owned by the web server, one per connection).
struct Cursor {
  uint64_t generation = 0;             // 0: no hello yet
  std::vector<uint64_t> mesh_version;  // per topology object: the version it has
  std::vector<uint64_t> mesh_step;     // per topology object: the step it has
  std::vector<uint64_t> raw_next;      // per seat: next raw-force sample to send
  std::vector<uint64_t> client_next;   // per seat: next client-force sample
};

// The viewer's own figures for the state message.
struct ViewerFigures {
  std::size_t connections = 0;
  std::optional<double> latency_ms_median;  // server step -> applied in a page
};

class SessionModel {
 public:
  // `topology` must outlive the model.
  SessionModel(const observe::SceneTopology& topology, SessionModelOptions options);

  // Every message kind the viewer reads, with its receive time (CLOCK_MONOTONIC ns).
  void on_keyframe(const v1::MeshKeyframe& kf, int64_t now_ns);
  void on_delta(const v1::MeshDelta& delta, int64_t now_ns);
  void on_status(const v1::SessionStatus& status, int64_t now_ns);
  void on_command(const v1::ToolCommand& command, int64_t now_ns);
  void on_feedback(const v1::Feedback& feedback, int64_t now_ns);

  // The messages for one connection; false when it has nothing new of that kind. hello() comes
  // first: until the cursor has the current generation, mesh() and state() send nothing.
  bool hello(Cursor& cursor, std::string& out) const;
  // Appends the message to `out` (the caller may have put headroom in front); its step is the
  // newest step in it, what the page acknowledges.
  bool mesh(Cursor& cursor, std::vector<unsigned char>& out, uint64_t& step) const;
  // `seq` numbers the connection's state messages: the page echoes it ({"seen": seq}).
  void state(Cursor& cursor, int64_t now_ns, uint64_t seq, const ViewerFigures& viewer,
             std::string& out) const;

  // When the server ended `step` (its Feedback's server_time_ns), if still known: the start of the
  // step -> page latency (same host only: CLOCK_MONOTONIC of one machine).
  std::optional<int64_t> server_time_of(uint64_t step) const;

  uint64_t generation() const { return generation_; }
  const client::MeshReceiver& receiver() const { return receiver_; }
  // "waiting", "running", "paused", "ended" or "gone".
  std::string session_state(int64_t now_ns) const;
  // A server runs another scene than --scene, or sends objects that do not fit it ("" if none).
  const std::string& topology_error() const { return topology_error_; }

 private:
  template <class T>
  struct Ring {
    std::vector<T> items;
    uint64_t count = 0;  // pushed so far: item i (i < count, count - i <= size) is items[i % size]
    void push(const T& t) {
      items[count % items.size()] = t;
      ++count;
    }
  };
  struct RawSample {
    uint64_t step = 0;
    double t_s = 0;
    std::array<double, 3> force{};
  };
  struct ClientSample {
    uint64_t seq = 0;
    double t_s = 0;
    std::array<double, 3> response{}, mapped{}, device{};
  };
  struct Seat {
    std::optional<v1::ToolCommand> command;
    int64_t command_ns = 0;
    std::optional<v1::Feedback> feedback;
    int64_t feedback_ns = 0;
    uint64_t driver = 0;  // client id of the newest command
    int32_t driver_strength = 0;
    std::optional<uint64_t> taken_from;  // the driver a stronger client took the seat from
    uint64_t driver_changes = 0;
    bool status_connected = false;
    std::string user;
    int64_t last_sample_device_ns = 0;
    Ring<RawSample> raw;
    Ring<ClientSample> client;
  };
  struct Object {
    const observe::ObjectTopology* topology = nullptr;
    std::optional<uint32_t> wire_id;  // the server's object_id, once its keyframe arrived
    std::vector<uint64_t> vertex_version;
    uint64_t version = 0;
  };

  void touch(int64_t now_ns);
  void reset();
  void apply_keyframe(const v1::MeshKeyframe& kf);
  Seat& seat(uint32_t index);
  Object* object_of(uint32_t wire_id, const std::string& name, uint32_t vertex_count);
  void mark_changed(Object& o, std::span<const uint32_t> indices);
  double seconds(int64_t ns) const { return static_cast<double>(ns - t0_ns_) * 1e-9; }

  const observe::SceneTopology& topology_;
  SessionModelOptions options_;
  std::string topology_json_;  // the hello message's objects: the same for every generation
  int64_t t0_ns_ = 0;          // the first message's time: the page's time axis starts there
  uint64_t generation_ = 1;
  client::MeshReceiver receiver_;
  std::vector<Object> objects_;  // topology order
  std::vector<Seat> seats_;
  std::optional<v1::SessionStatus> status_;
  int64_t last_server_ns_ = 0;  // newest message from the server (any kind)
  bool ended_ = false;          // SESSION_STOPPING seen
  std::string topology_error_;
  // The newest keyframe of each wire object: when a new server incarnation is detected by its
  // status, the keyframe it sent just before (rejected then as older than the old state) starts it.
  std::vector<std::pair<v1::MeshKeyframe, int64_t>> last_keyframes_;
  std::array<std::pair<uint64_t, int64_t>, 1024> server_times_{};  // step % size -> (step, ns)
};

}  // namespace hvss::view
