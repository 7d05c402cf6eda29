// Writes the seed corpus of fuzz_wire (tests/fuzz/corpus/wire/) with the real encoders, so the
// seeds are what a server and a client actually send: a ToolCommand, a Feedback with a contact
// model, a SessionStatus, and mesh streams (keyframe + delta chain, a lost delta, a duplicate, a
// resynchronising keyframe). Usage: make_wire_seeds <output folder>. Rerun it when wire.proto
// changes and commit the result.

#include "common/transport/codec.h"
#include "common/transport/mesh_codec.h"
#include "common/transport/topics.h"
#include "tests/fuzz/wire_records.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using hvss::transport::Kind;

std::uint8_t topic_of(Kind k) {
  return static_cast<std::uint8_t>(static_cast<std::uint32_t>(k) - 1);
}

template <class Msg>
void add(std::string& stream, const Msg& msg, std::uint8_t seat) {
  constexpr Kind kind = hvss::transport::MessageKind<Msg>::value;
  std::string payload;
  if (!hvss::transport::encode_payload(msg, payload)) throw std::runtime_error("encode failed");
  hvss::fuzz::append_record(stream, topic_of(kind), static_cast<std::uint8_t>(kind), seat, payload);
}

void write(const std::filesystem::path& dir, const std::string& name, const std::string& bytes) {
  std::ofstream os(dir / name, std::ios::binary);
  os.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!os) throw std::runtime_error("cannot write " + (dir / name).string());
}

void set(hvss::v1::Vec3& v, double x, double y, double z) {
  v.set_x(x);
  v.set_y(y);
  v.set_z(z);
}

hvss::v1::ToolCommand command() {
  hvss::v1::ToolCommand c;
  c.set_seat(0);
  c.set_seq(41);
  c.set_device_time_ns(123456789);
  set(*c.mutable_position(), 0.025, 0.005, 0.03212);
  set(*c.mutable_velocity(), 0, 0, -0.01);
  c.mutable_orientation()->set_w(1);
  c.set_buttons(1);
  return c;
}

hvss::v1::Feedback feedback() {
  hvss::v1::Feedback f;
  f.set_seat(0);
  f.set_command_seq(41);
  f.set_command_device_time_ns(123456789);
  f.set_server_step(7);
  f.set_server_time_ns(123999999);
  set(*f.mutable_force(), 0, 0, 0.3);
  auto& m = *f.mutable_model();
  m.set_valid(true);
  set(*m.mutable_contact_point(), 0.025, 0.005, 0.02212);
  set(*m.mutable_normal(), 0, 0, 1);
  for (int i = 0; i < 9; ++i) m.add_stiffness(i == 8 ? -300.0 : 0.0);
  set(*m.mutable_reference_position(), 0.025, 0.005, 0.0221);
  set(*m.mutable_reference_force(), 0, 0, 0.03);
  return f;
}

hvss::v1::SessionStatus status() {
  hvss::v1::SessionStatus s;
  s.set_session("hvss");
  s.set_scene("kidney_tumor");
  auto& seat = *s.add_seats();
  seat.set_seat(0);
  seat.set_user("fuzz");
  seat.set_connected(true);
  s.set_server_rate_hz(500);
  s.set_state(hvss::v1::SESSION_RUNNING);
  s.add_objects("kidney");
  s.add_objects("tumour");
  s.set_server_step(7);
  return s;
}

// A small deforming object: 6 vertices on a line, pressed a little more each step.
std::vector<double> positions(int step) {
  std::vector<double> p;
  for (int v = 0; v < 6; ++v) {
    p.push_back(0.01 * v);
    p.push_back(0.0);
    p.push_back(v % 2 == 0 ? -1e-4 * step : 0.0);
  }
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s <output folder>\n", argv[0]);
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  std::filesystem::create_directories(dir);

  std::string s;
  add(s, command(), 0);
  write(dir, "tool_command.bin", s);

  s.clear();
  add(s, feedback(), 0);
  write(dir, "feedback.bin", s);

  s.clear();
  add(s, status(), 0);
  write(dir, "session_status.bin", s);

  // Keyframe then a chain of deltas, as the server streams object 1 ("tumour").
  hvss::v1::MeshKeyframe kf;
  hvss::transport::make_keyframe(1, "tumour", 10, positions(0), kf);
  hvss::transport::MeshDeltaEncoder enc(1e-6, 1e-6);
  enc.reset(kf);
  std::vector<hvss::v1::MeshDelta> deltas(4);
  for (int i = 0; i < 4; ++i) {
    if (!enc.encode(11 + static_cast<uint64_t>(i), positions(i + 1), deltas[i])) return 1;
  }
  s.clear();
  add(s, kf, 1);
  for (const auto& d : deltas) add(s, d, 1);
  write(dir, "mesh_chain.bin", s);

  // Lost delta (wrong base), a duplicate, then a keyframe that resynchronises.
  s.clear();
  add(s, kf, 1);
  add(s, deltas[0], 1);
  add(s, deltas[0], 1);
  add(s, deltas[2], 1);
  hvss::v1::MeshKeyframe resync;
  hvss::transport::make_keyframe(1, "tumour", 13, enc.receiver_state(), resync);
  add(s, resync, 1);
  add(s, deltas[3], 1);
  write(dir, "mesh_resync.bin", s);

  // One of everything, as a client that also observes meshes sees it.
  s.clear();
  add(s, status(), 0);
  add(s, command(), 0);
  add(s, kf, 1);
  add(s, feedback(), 0);
  add(s, deltas[0], 1);
  write(dir, "session.bin", s);
  return 0;
}
