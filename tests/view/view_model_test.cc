// hvss-view's logic without DDS, sockets or a browser (client/view/session_model.h,
// view_options.h): what a connection is sent is the newest state, coalesced over any number of
// deltas; a new server incarnation restarts the page; force histories are bounded per message;
// takeover follows ownership strength; the access rules parse and compare as documented.

#include "client/view/session_model.h"
#include "client/view/view_options.h"
#include "common/transport/mesh_codec.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstring>

namespace {

using hvss::view::Cursor;
using hvss::view::SessionModel;
using nlohmann::json;

// A two-object scene: "a" with 4 vertices, "b" with 3 (no triangles needed here).
hvss::observe::SceneTopology topology() {
  hvss::observe::SceneTopology t;
  t.scene_name = "test_scene";
  t.objects.push_back({"a", std::vector<double>(12, 0.0), {}, {{0, 1, 2}}});
  t.objects.push_back({"b", std::vector<double>(9, 1.0), {}, {}});
  return t;
}

struct Block {
  uint32_t object = 0;
  uint64_t step = 0;
  std::vector<uint32_t> indices;
  std::vector<float> xyz;
};

// Parses a mesh message (the layout in session_model.h).
std::vector<Block> parse(const std::vector<unsigned char>& m, uint64_t& step) {
  auto u32 = [&](std::size_t at) {
    uint32_t v;
    std::memcpy(&v, &m[at], 4);
    return v;
  };
  auto f64 = [&](std::size_t at) {
    double v;
    std::memcpy(&v, &m[at], 8);
    return v;
  };
  EXPECT_EQ(u32(0), hvss::view::kMeshMessageType);
  const uint32_t blocks = u32(4);
  step = static_cast<uint64_t>(f64(8));
  std::size_t at = 16;
  std::vector<Block> out;
  for (uint32_t b = 0; b < blocks; ++b) {
    Block k;
    k.object = u32(at);
    const uint32_t n = u32(at + 4);
    k.step = static_cast<uint64_t>(f64(at + 8));
    at += 16;
    for (uint32_t i = 0; i < n; ++i) k.indices.push_back(u32(at + 4 * i));
    at += 4 * n;
    for (uint32_t i = 0; i < 3 * n; ++i) {
      float f;
      std::memcpy(&f, &m[at + 4 * i], 4);
      k.xyz.push_back(f);
    }
    at += 12 * n;
    out.push_back(k);
  }
  EXPECT_EQ(at, m.size());
  return out;
}

hvss::v1::MeshKeyframe keyframe(uint32_t id, const std::string& name, uint64_t step,
                                const std::vector<double>& p) {
  hvss::v1::MeshKeyframe kf;
  hvss::transport::make_keyframe(id, name, step, p, kf);
  return kf;
}

hvss::v1::SessionStatus status(uint64_t step,
                               hvss::v1::SessionState state = hvss::v1::SESSION_RUNNING) {
  hvss::v1::SessionStatus s;
  s.set_scene("test_scene");
  s.set_state(state);
  s.set_server_step(step);
  for (const std::string name : {"a", "b"}) s.add_objects()->assign(name);
  return s;
}

TEST(ViewModel, OneMeshMessageCarriesEveryChangeSinceTheConnectionsLast) {
  const auto t = topology();
  SessionModel m(t, {});
  m.on_status(status(0), 1);
  m.on_keyframe(keyframe(0, "a", 0, std::vector<double>(12, 0.0)), 2);
  m.on_keyframe(keyframe(1, "b", 0, std::vector<double>(9, 1.0)), 3);

  Cursor c;
  std::string hello;
  ASSERT_TRUE(m.hello(c, hello));
  EXPECT_EQ(json::parse(hello)["objects"].size(), 2u);
  EXPECT_FALSE(m.hello(c, hello));  // once per generation
  std::vector<unsigned char> out;
  uint64_t step = 0;
  ASSERT_TRUE(m.mesh(c, out, step));  // the keyframes: every vertex (they differ from nothing)
  EXPECT_EQ(parse(out, step)[0].indices.size(), 4u);
  out.clear();
  EXPECT_FALSE(m.mesh(c, out, step));  // nothing new

  // Three deltas of "a" while the connection is busy: one message, the union, the newest values.
  hvss::transport::MeshDeltaEncoder enc(1e-6, 1e-5);
  enc.reset(keyframe(0, "a", 0, std::vector<double>(12, 0.0)));
  std::vector<double> p(12, 0.0);
  for (uint64_t s = 1; s <= 3; ++s) {
    p[3 * (s - 1)] = 0.001 * static_cast<double>(s);  // vertex s-1 moves along x
    p[9] = 0.0005 * static_cast<double>(s);           // vertex 3 moves every time
    hvss::v1::MeshDelta d;
    ASSERT_TRUE(enc.encode(s, p, d));
    m.on_delta(d, 10 + static_cast<int64_t>(s));
  }
  ASSERT_TRUE(m.mesh(c, out, step));
  const auto blocks = parse(out, step);
  EXPECT_EQ(step, 3u);
  ASSERT_EQ(blocks.size(), 1u);  // "b" did not change
  EXPECT_EQ(blocks[0].object, 0u);
  EXPECT_EQ(blocks[0].step, 3u);
  EXPECT_EQ(blocks[0].indices, (std::vector<uint32_t>{0, 1, 2, 3}));
  const auto& r = m.receiver().mesh(0)->positions;
  for (std::size_t i = 0; i < blocks[0].xyz.size(); ++i)
    EXPECT_EQ(blocks[0].xyz[i], static_cast<float>(r[i]));
  EXPECT_NEAR(blocks[0].xyz[9], 0.0015, 1e-5);

  // A second connection that joins now gets everything in one message too.
  Cursor late;
  ASSERT_TRUE(m.hello(late, hello));
  out.clear();
  ASSERT_TRUE(m.mesh(late, out, step));
  EXPECT_EQ(parse(out, step).size(), 2u);
}

TEST(ViewModel, AStepWithNoVertexMovedStillReachesThePage) {
  const auto t = topology();
  SessionModel m(t, {});
  m.on_keyframe(keyframe(0, "a", 0, std::vector<double>(12, 0.0)), 1);
  Cursor c;
  std::string hello;
  m.hello(c, hello);
  std::vector<unsigned char> out;
  uint64_t step = 0;
  ASSERT_TRUE(m.mesh(c, out, step));
  // The final keyframe of a server at rest: the same positions at a later step.
  m.on_keyframe(keyframe(0, "a", 500, std::vector<double>(12, 0.0)), 2);
  out.clear();
  ASSERT_TRUE(m.mesh(c, out, step));
  const auto blocks = parse(out, step);
  ASSERT_EQ(blocks.size(), 1u);
  EXPECT_EQ(blocks[0].step, 500u);
  EXPECT_TRUE(blocks[0].indices.empty());
}

TEST(ViewModel, ANewServerIncarnationRestartsThePageFromItsKeyframe) {
  const auto t = topology();
  SessionModel m(t, {});
  m.on_status(status(0), 1);
  m.on_keyframe(keyframe(0, "a", 0, std::vector<double>(12, 0.0)), 2);
  m.on_keyframe(keyframe(0, "a", 900, std::vector<double>(12, 0.002)), 3);
  m.on_status(status(900, hvss::v1::SESSION_STOPPING), 4);
  EXPECT_EQ(m.session_state(5), "ended");
  Cursor c;
  std::string hello;
  ASSERT_TRUE(m.hello(c, hello));
  const uint64_t g = m.generation();

  // The next server's keyframe comes before its status: older than the state, so rejected...
  m.on_keyframe(keyframe(0, "a", 0, std::vector<double>(12, 0.0)), 1'000'000'000);
  EXPECT_EQ(m.receiver().mesh(0)->step, 900u);
  // ...until its status shows a new incarnation: the page starts again, from that keyframe.
  m.on_status(status(0), 1'100'000'000);
  EXPECT_EQ(m.generation(), g + 1);
  EXPECT_EQ(m.session_state(1'200'000'000), "running");
  ASSERT_NE(m.receiver().mesh(0), nullptr);
  EXPECT_EQ(m.receiver().mesh(0)->step, 0u);
  std::vector<unsigned char> out;
  uint64_t step = 0;
  EXPECT_FALSE(m.mesh(c, out, step));  // the old generation's cursor gets nothing...
  ASSERT_TRUE(m.hello(c, hello));      // ...but a new hello
  EXPECT_EQ(json::parse(hello)["generation"], g + 1);
  ASSERT_TRUE(m.mesh(c, out, step));
  EXPECT_EQ(step, 0u);
  // Silence: gone after gone_after_s.
  EXPECT_EQ(m.session_state(1'100'000'000 + 4'000'000'000), "gone");
}

TEST(ViewModel, StateCarriesBoundedForceHistoriesAndTheTakeover) {
  const auto t = topology();
  SessionModel m(t, {});
  m.on_status(status(1), 1);
  hvss::v1::ToolCommand c;
  c.set_seat(0);
  c.set_client_id(0xaa);
  for (uint64_t k = 1; k <= 1000; ++k) {
    c.set_seq(k);
    c.set_forces_seq(k - 1 + (k == 1));  // forces of the previous tick
    c.set_device_time_ns(static_cast<int64_t>(k) * 1'000'000);
    c.mutable_device_force()->set_z(0.001 * static_cast<double>(k));
    m.on_command(c, static_cast<int64_t>(k) * 1'000'000);
    hvss::v1::Feedback f;
    f.set_seat(0);
    f.set_server_step(k);
    f.set_server_time_ns(static_cast<int64_t>(k) * 1'000'000);
    f.mutable_force()->set_z(0.5);
    m.on_feedback(f, static_cast<int64_t>(k) * 1'000'000);
  }
  Cursor cur;
  std::string hello, text;
  m.hello(cur, hello);
  m.state(cur, 1'000'000'000, 1, {}, text);
  json s = json::parse(text);
  EXPECT_EQ(s["n"], 1);
  const auto& seat = s["seats"][0];
  EXPECT_TRUE(seat["present"].get<bool>());
  EXPECT_EQ(seat["driver"], "00000000000000aa");
  EXPECT_FALSE(seat.contains("taken_from"));
  // 1000 feedbacks, 1 kHz commands kept every 4 ms: each series at most kMaxSamplesPerMessage,
  // the newest ones.
  EXPECT_EQ(seat["raw"].size(), hvss::view::kMaxSamplesPerMessage);
  EXPECT_EQ(seat["raw"].back()[0], 1000);
  EXPECT_LE(seat["client"].size(), hvss::view::kMaxSamplesPerMessage);
  EXPECT_GE(seat["client"].size(), 200u);
  EXPECT_EQ(m.server_time_of(1000), 1'000'000'000);
  text.clear();
  m.state(cur, 1'000'000'000, 2, {}, text);
  EXPECT_TRUE(json::parse(text)["seats"][0]["raw"].empty());  // nothing new for this cursor

  // An instructor (higher strength) takes the seat over; when it stops, the seat is handed back.
  c.set_client_id(0xbb);
  c.set_ownership_strength(10);
  m.on_command(c, 1'001'000'000);
  text.clear();
  m.state(cur, 1'001'000'000, 3, {}, text);
  s = json::parse(text);
  EXPECT_EQ(s["seats"][0]["driver"], "00000000000000bb");
  EXPECT_EQ(s["seats"][0]["taken_from"], "00000000000000aa");
  c.set_client_id(0xaa);
  c.set_ownership_strength(0);
  m.on_command(c, 1'002'000'000);
  text.clear();
  m.state(cur, 1'002'000'000, 4, {}, text);
  EXPECT_FALSE(json::parse(text)["seats"][0].contains("taken_from"));
}

TEST(ViewModel, AServerWithAnotherSceneIsNamed) {
  const auto t = topology();
  SessionModel m(t, {});
  auto s = status(0);
  s.set_scene("other");
  m.on_status(s, 1);
  EXPECT_NE(m.topology_error().find("other"), std::string::npos);
  SessionModel m2(t, {});
  m2.on_keyframe(keyframe(0, "a", 0, std::vector<double>(6, 0.0)), 1);  // 2 vertices, not 4
  EXPECT_NE(m2.topology_error().find("vertices"), std::string::npos);
  EXPECT_EQ(m2.receiver().mesh(0), nullptr);
}

TEST(ViewOptions, ListenAddressTokenAndCookie) {
  using namespace hvss::view;
  EXPECT_EQ(parse_listen("127.0.0.1:8080").port, 8080);
  EXPECT_EQ(parse_listen("localhost:0").host, "127.0.0.1");
  EXPECT_EQ(parse_listen("[::1]:9000").host, "::1");
  EXPECT_THROW(parse_listen("127.0.0.1"), std::invalid_argument);
  EXPECT_THROW(parse_listen("127.0.0.1:70000"), std::invalid_argument);
  EXPECT_THROW(parse_listen("example.org:80"), std::invalid_argument);
  EXPECT_TRUE(is_loopback("127.0.0.1"));
  EXPECT_TRUE(is_loopback("127.5.6.7"));
  EXPECT_TRUE(is_loopback("::1"));
  EXPECT_FALSE(is_loopback("0.0.0.0"));
  EXPECT_FALSE(is_loopback("192.168.1.2"));
  EXPECT_FALSE(token_problem("abcdEFGH-1234_x.y~z"));
  EXPECT_TRUE(token_problem("short"));
  EXPECT_TRUE(token_problem("has space in it"));
  EXPECT_TRUE(token_problem("semi;colon-token"));
  EXPECT_TRUE(token_matches("abcdefgh", "abcdefgh"));
  EXPECT_FALSE(token_matches("abcdefgh", "abcdefgX"));
  EXPECT_FALSE(token_matches("abcdefgh", "abcdefghi"));
  EXPECT_FALSE(token_matches("abcdefgh", ""));
  EXPECT_EQ(cookie_token("a=1; hvss_token=XYZ; b=2"), "XYZ");
  EXPECT_EQ(cookie_token("hvss_token=XYZ"), "XYZ");
  EXPECT_FALSE(cookie_token("hvss_tokenx=XYZ; other=1"));
  EXPECT_FALSE(cookie_token(""));
}

}  // namespace
