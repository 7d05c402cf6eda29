#include "client/view/session_model.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstring>
#include <iterator>

namespace hvss::view {
namespace {

// Seats beyond this are not the server's (it has --max-seats, default 4): ignored, so a stray seat
// number cannot make the model allocate without bound.
constexpr uint32_t kMaxSeats = 64;
// A keyframe this recent may start a new server incarnation detected a moment later (on_status).
constexpr int64_t kKeyframeReuseNs = 5'000'000'000;

std::string quoted(const std::string& s) { return nlohmann::json(s).dump(); }

void put(std::string& out, const std::array<double, 3>& v) {
  fmt::format_to(std::back_inserter(out), "[{:.9g},{:.9g},{:.9g}]", v[0], v[1], v[2]);
}
void put(std::string& out, const v1::Vec3& v) { put(out, {v.x(), v.y(), v.z()}); }

std::string hex_id(uint64_t id) { return fmt::format("\"{:016x}\"", id); }

template <class T>
void append_raw(std::vector<unsigned char>& out, const T& value) {
  const auto* p = reinterpret_cast<const unsigned char*>(&value);
  out.insert(out.end(), p, p + sizeof(T));
}

// Topology part of the hello message: constant for the viewer's lifetime.
std::string topology_json(const observe::SceneTopology& topology) {
  std::string out = "[";
  for (std::size_t k = 0; k < topology.objects.size(); ++k) {
    const auto& o = topology.objects[k];
    if (k > 0) out += ',';
    fmt::format_to(std::back_inserter(out), R"({{"index":{},"name":{},"vertices":{},"triangles":[)",
                   k, quoted(o.name), o.rest_positions.size() / 3);
    for (std::size_t t = 0; t < o.surface.size(); ++t) {
      const auto& tri = o.surface[t];
      fmt::format_to(std::back_inserter(out), "{}{},{},{}", t > 0 ? "," : "", tri[0], tri[1],
                     tri[2]);
    }
    out += R"(],"rest":[)";
    for (std::size_t i = 0; i < o.rest_positions.size(); ++i)
      fmt::format_to(std::back_inserter(out), "{}{:.8g}", i > 0 ? "," : "", o.rest_positions[i]);
    out += "]}";
  }
  return out + "]";
}

}  // namespace

SessionModel::SessionModel(const observe::SceneTopology& topology, SessionModelOptions options)
    : topology_(topology), options_(std::move(options)), topology_json_(topology_json(topology)) {
  for (const auto& t : topology_.objects) {
    Object o;
    o.topology = &t;
    o.vertex_version.assign(t.rest_positions.size() / 3, 0);
    objects_.push_back(std::move(o));
  }
}

void SessionModel::touch(int64_t now_ns) {
  if (t0_ns_ == 0) t0_ns_ = now_ns;
}

void SessionModel::reset() {
  ++generation_;
  receiver_ = client::MeshReceiver{};
  for (auto& o : objects_) {
    o.wire_id.reset();
    std::fill(o.vertex_version.begin(), o.vertex_version.end(), 0);
    o.version = 0;
  }
  seats_.clear();
  status_.reset();
  ended_ = false;
  topology_error_.clear();
  server_times_.fill({0, 0});
}

SessionModel::Seat& SessionModel::seat(uint32_t index) {
  while (seats_.size() <= index) {
    Seat& s = seats_.emplace_back();
    s.raw.items.resize(options_.samples_kept);
    s.client.items.resize(options_.samples_kept);
  }
  return seats_[index];
}

SessionModel::Object* SessionModel::object_of(uint32_t wire_id, const std::string& name,
                                              uint32_t vertex_count) {
  for (auto& o : objects_) {
    if (o.wire_id == wire_id) return &o;
  }
  for (auto& o : objects_) {
    if (o.topology->name != name) continue;
    if (o.vertex_version.size() != vertex_count) {
      topology_error_ = fmt::format(
          "object '{}': the server sends {} vertices, scene '{}' has {} (is --scene the server's "
          "scene file?)",
          name, vertex_count, topology_.scene_name, o.vertex_version.size());
      return nullptr;
    }
    o.wire_id = wire_id;
    return &o;
  }
  topology_error_ = fmt::format("the server sends object '{}', which scene '{}' does not have",
                                name, topology_.scene_name);
  return nullptr;
}

void SessionModel::mark_changed(Object& o, std::span<const uint32_t> indices) {
  ++o.version;
  for (uint32_t i : indices) o.vertex_version[i] = o.version;
}

void SessionModel::on_keyframe(const v1::MeshKeyframe& kf, int64_t now_ns) {
  touch(now_ns);
  last_server_ns_ = now_ns;
  auto stored = std::find_if(last_keyframes_.begin(), last_keyframes_.end(),
                             [&](const auto& e) { return e.first.object_id() == kf.object_id(); });
  if (stored == last_keyframes_.end()) {
    last_keyframes_.emplace_back(kf, now_ns);
  } else {
    *stored = {kf, now_ns};
  }
  apply_keyframe(kf);
}

void SessionModel::apply_keyframe(const v1::MeshKeyframe& kf) {
  Object* o = object_of(kf.object_id(), kf.object(), kf.vertex_count());
  if (!o) return;
  std::vector<double> before;
  if (const auto* m = receiver_.mesh(kf.object_id())) before = m->positions;
  if (receiver_.on_keyframe(kf) != client::MeshResult::kApplied) return;
  const auto& now = receiver_.mesh(kf.object_id())->positions;
  std::vector<uint32_t> changed;
  for (uint32_t i = 0; 3 * static_cast<std::size_t>(i) < now.size(); ++i) {
    const std::size_t k = 3 * static_cast<std::size_t>(i);
    if (before.size() != now.size() || std::memcmp(&before[k], &now[k], 3 * sizeof(double)) != 0)
      changed.push_back(i);
  }
  if (!changed.empty()) mark_changed(*o, changed);
}

void SessionModel::on_delta(const v1::MeshDelta& delta, int64_t now_ns) {
  touch(now_ns);
  last_server_ns_ = now_ns;
  if (receiver_.on_delta(delta) != client::MeshResult::kApplied) return;
  for (auto& o : objects_) {
    if (o.wire_id != delta.object_id()) continue;
    mark_changed(o, std::span<const uint32_t>(delta.indices().data(),
                                              static_cast<std::size_t>(delta.indices_size())));
  }
}

void SessionModel::on_status(const v1::SessionStatus& status, int64_t now_ns) {
  touch(now_ns);
  // A new server incarnation: its steps start again, or it runs after the last one stopped.
  const bool restarted = status_ && (status.server_step() < status_->server_step() ||
                                     (ended_ && status.state() != v1::SESSION_STOPPING));
  if (restarted) {
    reset();
    for (const auto& [kf, when] : last_keyframes_) {
      if (now_ns - when <= kKeyframeReuseNs && kf.step() <= status.server_step())
        apply_keyframe(kf);
    }
  }
  status_ = status;
  last_server_ns_ = now_ns;
  if (status.state() == v1::SESSION_STOPPING) ended_ = true;
  if (status.scene() != topology_.scene_name) {
    topology_error_ = fmt::format("the server runs scene '{}', --scene is '{}'", status.scene(),
                                  topology_.scene_name);
  }
  for (const auto& info : status.seats()) {
    if (info.seat() >= kMaxSeats) continue;
    Seat& s = seat(info.seat());
    s.status_connected = info.connected();
    s.user = info.user();
  }
}

void SessionModel::on_command(const v1::ToolCommand& command, int64_t now_ns) {
  touch(now_ns);
  if (command.seat() >= kMaxSeats) return;
  Seat& s = seat(command.seat());
  if (command.client_id() != s.driver) {
    // Ownership (common/transport/topics.h): only a stronger writer takes a live seat over; a
    // weaker one drives it again when the stronger one stops (handed back).
    if (s.driver != 0 && command.ownership_strength() > s.driver_strength) {
      s.taken_from = s.driver;
    } else if (command.ownership_strength() < s.driver_strength ||
               command.client_id() == s.taken_from) {
      s.taken_from.reset();
    }
    if (s.driver != 0) ++s.driver_changes;
    s.driver = command.client_id();
  }
  s.driver_strength = command.ownership_strength();
  s.command = command;
  s.command_ns = now_ns;
  const auto period_ns = static_cast<int64_t>(options_.client_sample_period_s * 1e9);
  if (command.forces_seq() > 0 &&
      (s.client.count == 0 || command.device_time_ns() - s.last_sample_device_ns >= period_ns ||
       command.device_time_ns() < s.last_sample_device_ns)) {
    const auto v = [](const v1::Vec3& x) { return std::array<double, 3>{x.x(), x.y(), x.z()}; };
    s.client.push({command.forces_seq(), seconds(now_ns), v(command.response_force()),
                   v(command.mapped_force()), v(command.device_force())});
    s.last_sample_device_ns = command.device_time_ns();
  }
}

void SessionModel::on_feedback(const v1::Feedback& feedback, int64_t now_ns) {
  touch(now_ns);
  last_server_ns_ = now_ns;
  if (feedback.seat() >= kMaxSeats) return;
  Seat& s = seat(feedback.seat());
  s.feedback = feedback;
  s.feedback_ns = now_ns;
  const auto& f = feedback.force();
  s.raw.push({feedback.server_step(), seconds(now_ns), {f.x(), f.y(), f.z()}});
  server_times_[feedback.server_step() % server_times_.size()] = {feedback.server_step(),
                                                                  feedback.server_time_ns()};
}

std::optional<int64_t> SessionModel::server_time_of(uint64_t step) const {
  const auto& [s, ns] = server_times_[step % server_times_.size()];
  if (s != step || ns == 0) return std::nullopt;
  return ns;
}

std::string SessionModel::session_state(int64_t now_ns) const {
  if (last_server_ns_ == 0) return "waiting";
  if (ended_) return "ended";
  if (static_cast<double>(now_ns - last_server_ns_) * 1e-9 > options_.gone_after_s) return "gone";
  if (status_ && status_->state() == v1::SESSION_PAUSED) return "paused";
  return "running";
}

bool SessionModel::hello(Cursor& cursor, std::string& out) const {
  if (cursor.generation == generation_) return false;
  cursor.generation = generation_;
  cursor.mesh_version.assign(objects_.size(), 0);
  cursor.mesh_step.assign(objects_.size(), 0);
  cursor.raw_next.clear();
  cursor.client_next.clear();
  out = fmt::format(
      R"({{"type":"hello","generation":{},"session":{},"scene":{},"tool_radius_m":{:.9g},)"
      R"("colour_max_m":{:.9g},"max_samples":{},"objects":{}}})",
      generation_, quoted(options_.session), quoted(topology_.scene_name), options_.tool_radius_m,
      options_.colour_max_m, kMaxSamplesPerMessage, topology_json_);
  return true;
}

bool SessionModel::mesh(Cursor& cursor, std::vector<unsigned char>& out, uint64_t& step) const {
  if (cursor.generation != generation_) return false;
  const std::size_t header = out.size();
  append_raw(out, kMeshMessageType);
  append_raw(out, uint32_t{0});  // blocks, filled in below
  append_raw(out, 0.0);          // newest step, filled in below
  uint32_t blocks = 0;
  step = 0;
  for (std::size_t k = 0; k < objects_.size(); ++k) {
    const Object& o = objects_[k];
    if (!o.wire_id) continue;
    const client::ReceivedMesh* m = receiver_.mesh(*o.wire_id);
    if (!m || !m->in_sync) continue;  // the page keeps what it has until the next keyframe
    if (o.version <= cursor.mesh_version[k] && m->step == cursor.mesh_step[k]) continue;
    std::vector<uint32_t> changed;
    for (uint32_t i = 0; i < o.vertex_version.size(); ++i) {
      if (o.vertex_version[i] > cursor.mesh_version[k]) changed.push_back(i);
    }
    cursor.mesh_version[k] = o.version;
    cursor.mesh_step[k] = m->step;
    append_raw(out, static_cast<uint32_t>(k));
    append_raw(out, static_cast<uint32_t>(changed.size()));
    append_raw(out, static_cast<double>(m->step));
    for (uint32_t i : changed) append_raw(out, i);
    for (uint32_t i : changed) {
      for (int c = 0; c < 3; ++c) append_raw(out, static_cast<float>(m->positions[3 * i + c]));
    }
    step = std::max(step, m->step);
    ++blocks;
  }
  if (blocks == 0) {
    out.resize(header);
    return false;
  }
  std::memcpy(&out[header + 4], &blocks, sizeof blocks);
  const double s = static_cast<double>(step);
  std::memcpy(&out[header + 8], &s, sizeof s);
  return true;
}

void SessionModel::state(Cursor& cursor, int64_t now_ns, uint64_t seq, const ViewerFigures& viewer,
                         std::string& out) const {
  auto it = std::back_inserter(out);
  fmt::format_to(it,
                 R"({{"type":"state","n":{},"generation":{},"t":{:.6f},"session":{{"state":"{}",)",
                 seq, generation_, seconds(now_ns), session_state(now_ns));
  fmt::format_to(it, R"("error":{},"since_server_s":{:.3f})", quoted(topology_error_),
                 last_server_ns_ ? static_cast<double>(now_ns - last_server_ns_) * 1e-9 : -1.0);
  if (status_) {
    const auto& s = *status_;
    fmt::format_to(it,
                   R"(,"name":{},"scene":{},"server_step":{},"rate_hz":{:.6g},)"
                   R"("measured_rate_hz":{:.6g},"overruns":{},"step_us_mean":{:.6g},)"
                   R"("step_us_max":{:.6g},"injected_delay_ms":{:.6g},"mesh_rate_hz":{:.6g})",
                   quoted(s.session()), quoted(s.scene()), s.server_step(), s.server_rate_hz(),
                   s.measured_rate_hz(), s.overruns(), s.step_us_mean(), s.step_us_max(),
                   s.injected_delay_s() * 1e3, s.mesh_rate_hz());
    if (ended_) fmt::format_to(it, R"(,"final_step":{})", s.server_step());
  }
  out += R"(},"seats":[)";
  cursor.raw_next.resize(seats_.size(), 0);
  cursor.client_next.resize(seats_.size(), 0);
  for (std::size_t i = 0; i < seats_.size(); ++i) {
    const Seat& s = seats_[i];
    const bool present = s.feedback && static_cast<double>(now_ns - s.feedback_ns) * 1e-9 < 0.3;
    fmt::format_to(it, R"({}{{"seat":{},"user":{},"present":{},"listed":{})", i > 0 ? "," : "", i,
                   quoted(s.user), present, s.status_connected);
    if (s.command) {
      const auto& c = *s.command;
      fmt::format_to(it, R"(,"driver":{},"strength":{},"driver_changes":{},"pose":)",
                     hex_id(s.driver), s.driver_strength, s.driver_changes);
      put(out, c.position());
      fmt::format_to(it, R"(,"buttons":{},"command_age_s":{:.3f})", c.buttons(),
                     static_cast<double>(now_ns - s.command_ns) * 1e-9);
      if (s.taken_from) fmt::format_to(it, R"(,"taken_from":{})", hex_id(*s.taken_from));
      if (c.forces_seq() > 0) {
        fmt::format_to(it, R"(,"forces_seq":{},"response":)", c.forces_seq());
        put(out, c.response_force());
        out += R"(,"mapped":)";
        put(out, c.mapped_force());
        out += R"(,"device":)";
        put(out, c.device_force());
        out += R"(,"variance":)";
        put(out, c.device_force_variance());
      }
      if (c.round_trip_s() > 0)
        fmt::format_to(it, R"(,"round_trip_ms":{:.4g})", c.round_trip_s() * 1e3);
      if (c.injected_delay_s() > 0)
        fmt::format_to(it, R"(,"injected_delay_ms":{:.4g})", c.injected_delay_s() * 1e3);
    }
    if (s.feedback) {
      fmt::format_to(it, R"(,"force_step":{},"force":)", s.feedback->server_step());
      put(out, s.feedback->force());
      fmt::format_to(it, R"(,"contact_model":{})", s.feedback->model().valid());
    }
    // New samples, at most kMaxSamplesPerMessage of each series (the newest ones).
    const auto window = [](uint64_t next, uint64_t count, std::size_t kept) {
      const uint64_t oldest = count > kept ? count - kept : 0;
      const uint64_t limit = count > kMaxSamplesPerMessage ? count - kMaxSamplesPerMessage : 0;
      return std::max({next, oldest, limit});
    };
    out += R"(,"raw":[)";
    for (uint64_t k = window(cursor.raw_next[i], s.raw.count, s.raw.items.size()), first = k;
         k < s.raw.count; ++k) {
      const RawSample& r = s.raw.items[k % s.raw.items.size()];
      fmt::format_to(it, "{}[{},{:.6f},{:.9g},{:.9g},{:.9g}]", k > first ? "," : "", r.step, r.t_s,
                     r.force[0], r.force[1], r.force[2]);
    }
    cursor.raw_next[i] = s.raw.count;
    out += R"(],"client":[)";
    for (uint64_t k = window(cursor.client_next[i], s.client.count, s.client.items.size()),
                  first = k;
         k < s.client.count; ++k) {
      const ClientSample& c = s.client.items[k % s.client.items.size()];
      fmt::format_to(it, "{}[{},{:.6f}", k > first ? "," : "", c.seq, c.t_s);
      for (const auto* v : {&c.response, &c.mapped, &c.device})
        fmt::format_to(it, ",{:.9g},{:.9g},{:.9g}", (*v)[0], (*v)[1], (*v)[2]);
      out += ']';
    }
    cursor.client_next[i] = s.client.count;
    out += "]}";
  }
  fmt::format_to(it, R"(],"viewer":{{"connections":{})", viewer.connections);
  if (viewer.latency_ms_median)
    fmt::format_to(it, R"(,"latency_ms_median":{:.4g})", *viewer.latency_ms_median);
  out += "}}";
}

}  // namespace hvss::view
