// Real DDS on loopback: typed exchange, late joiners, partitions, drops of bad envelopes.
#include <dds/dds.h>

#include <algorithm>
#include <atomic>
#include <limits>
#include <mutex>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/transport/clock.h"
#include "common/transport/participant.h"
#include "common/transport/reader.h"
#include "common/transport/writer.h"
#include "hvss_envelope.h"
#include "tests/unit/transport/dds_test_support.h"

namespace hvss::transport {
namespace {

using namespace std::chrono_literals;
using hvss::v1::Feedback;
using hvss::v1::MeshKeyframe;
using hvss::v1::SessionStatus;
using hvss::v1::ToolCommand;
using testing::DdsTest;
using testing::eventually;
using testing::test_domain_id;
using testing::test_session;

class TransportTest : public DdsTest {};

ToolCommand command(uint32_t seat, uint64_t seq) {
  ToolCommand c;
  c.set_seat(seat);
  c.set_seq(seq);
  c.set_device_time_ns(monotonic_ns());
  c.mutable_position()->set_x(0.01 * static_cast<double>(seq));
  c.mutable_orientation()->set_w(1);
  c.set_buttons(1);
  return c;
}

TEST_F(TransportTest, ToolCommandAndFeedbackRoundTrip) {
  Domain domain(test_domain_id());
  ASSERT_EQ(domain.config_source(), ConfigSource::kEmbeddedLoopback);
  const std::string session = test_session("exchange");
  Participant server(domain, session);
  Participant client(domain, session);

  std::mutex mu;
  std::vector<Sample<ToolCommand>> got;
  Reader<ToolCommand> commands(server, {.seat = std::nullopt, .on_sample = [&](const auto& s) {
                                          std::lock_guard lock(mu);
                                          got.push_back(s);
                                        }});
  Reader<Feedback> feedback(client, {.seat = 3, .on_sample = {}});
  Writer<ToolCommand> cmd_writer(client);
  Writer<Feedback> fb_writer(server);
  ASSERT_TRUE(cmd_writer.wait_for_readers(1, 5s));
  ASSERT_TRUE(fb_writer.wait_for_readers(1, 5s));

  // Best effort: resend until one arrives (on loopback the first one normally does).
  const int64_t before = monotonic_ns();
  uint64_t seq = 41;
  ASSERT_TRUE(eventually([&] {
    ++seq;
    EXPECT_EQ(cmd_writer.write(3, seq, command(3, seq)), WriteStatus::kOk);
    std::lock_guard lock(mu);
    return !got.empty();
  }));
  const Sample<ToolCommand> c = [&] {
    std::lock_guard lock(mu);
    return got.back();
  }();
  EXPECT_EQ(c.header.seat, 3u);
  EXPECT_GE(c.header.seq, 42u);
  EXPECT_EQ(c.msg.seq(), c.header.seq);
  EXPECT_EQ(c.header.kind, static_cast<uint32_t>(Kind::kToolCommand));
  EXPECT_GE(c.header.send_stamp_ns, before);
  EXPECT_GE(c.recv_stamp_ns, c.header.send_stamp_ns);
  EXPECT_EQ(c.msg.version(), kWireVersion);
  EXPECT_DOUBLE_EQ(c.msg.position().x(), 0.01 * static_cast<double>(c.header.seq));
  EXPECT_EQ(c.msg.buttons(), 1u);

  // Feedback back, written from the test thread (never from the listener callback).
  Feedback fb;
  fb.set_seat(3);
  fb.set_command_seq(c.msg.seq());
  fb.set_command_device_time_ns(c.msg.device_time_ns());
  fb.set_server_step(1000);
  fb.set_server_time_ns(monotonic_ns());
  fb.mutable_force()->set_z(0.75);
  auto* m = fb.mutable_model();
  m->set_valid(true);
  for (int i = 0; i < 9; ++i) m->add_stiffness(i % 4 == 0 ? -200.0 : 0.0);
  m->mutable_normal()->set_z(1);
  m->mutable_reference_force()->set_z(0.75);
  Feedback other = fb;
  other.set_seat(4);  // another seat: filtered out by the client's reader
  ASSERT_TRUE(eventually([&] {
    EXPECT_EQ(fb_writer.write(4, 1, other), WriteStatus::kOk);
    EXPECT_EQ(fb_writer.write(3, 7, fb), WriteStatus::kOk);
    return feedback.latest() != nullptr;
  }));
  const Sample<Feedback>* f = feedback.latest();
  EXPECT_EQ(f->header.seat, 3u);
  EXPECT_EQ(f->header.seq, 7u);
  EXPECT_EQ(f->msg.command_seq(), c.msg.seq());
  EXPECT_EQ(f->msg.model().stiffness_size(), 9);
  EXPECT_DOUBLE_EQ(f->msg.force().z(), 0.75);
  EXPECT_EQ(feedback.drops().total(), 0u);
  EXPECT_EQ(commands.drops().total(), 0u);
}

TEST_F(TransportTest, WriterRefusesWhatReadersWouldDrop) {
  Domain domain(test_domain_id());
  Participant p(domain, test_session("refuse"));
  Writer<ToolCommand> w(p);
  ToolCommand c = command(1, 1);
  c.mutable_velocity()->set_y(std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(w.write(1, 1, c), WriteStatus::kInvalid);
  EXPECT_EQ(w.write(2, 1, command(1, 1)), WriteStatus::kInvalid) << "seat != key";
  EXPECT_EQ(w.write(1, 1, command(1, 1)), WriteStatus::kOk);
}

MeshKeyframe keyframe(uint32_t object, uint64_t step) {
  MeshKeyframe k;
  k.set_object_id(object);
  k.set_object("obj" + std::to_string(object));
  k.set_step(step);
  k.set_vertex_count(100);
  for (int i = 0; i < 300; ++i) k.add_positions(static_cast<float>(i) * 1e-3f);
  return k;
}

TEST_F(TransportTest, LateJoinerGetsLatestKeyframePerObjectAndStatus) {
  Domain domain(test_domain_id());
  const std::string session = test_session("late");
  Participant server(domain, session);
  Writer<MeshKeyframe> kf(server);
  Writer<SessionStatus> st(server);
  ASSERT_EQ(kf.write(0, 1, keyframe(0, 10)), WriteStatus::kOk);
  ASSERT_EQ(kf.write(0, 2, keyframe(0, 20)), WriteStatus::kOk);  // replaces step 10 (keep-last 1)
  ASSERT_EQ(kf.write(1, 1, keyframe(1, 20)), WriteStatus::kOk);
  SessionStatus status;
  status.set_session(session);
  status.set_server_rate_hz(1000);
  status.set_state(hvss::v1::SESSION_RUNNING);
  status.add_objects("obj0");
  status.add_objects("obj1");
  ASSERT_EQ(st.write(0, 1, status), WriteStatus::kOk);

  // The observer joins afterwards.
  Participant observer(domain, session);
  std::mutex mu;
  std::vector<std::pair<uint32_t, uint64_t>> frames;  // (object, step)
  Reader<MeshKeyframe> kr(observer, {.seat = std::nullopt, .on_sample = [&](const auto& s) {
                                       std::lock_guard lock(mu);
                                       frames.emplace_back(s.msg.object_id(), s.msg.step());
                                     }});
  Reader<SessionStatus> sr(observer);
  ASSERT_TRUE(eventually([&] {
    std::lock_guard lock(mu);
    return frames.size() >= 2;
  }));
  ASSERT_TRUE(eventually([&] { return sr.latest() != nullptr; }));
  std::this_thread::sleep_for(100ms);  // anything more would arrive by now
  {
    std::lock_guard lock(mu);
    ASSERT_EQ(frames.size(), 2u);
    std::sort(frames.begin(), frames.end());
    EXPECT_EQ(frames[0], std::make_pair(0u, uint64_t{20}));
    EXPECT_EQ(frames[1], std::make_pair(1u, uint64_t{20}));
  }
  EXPECT_EQ(sr.latest()->msg.state(), hvss::v1::SESSION_RUNNING);
  EXPECT_EQ(sr.latest()->msg.objects_size(), 2);
  EXPECT_EQ(kr.drops().total(), 0u);
}

// Same over the real UDP path: two domains of this process that share one wire domain id
// (ExternalDomainId), as a server and an observer process would.
TEST_F(TransportTest, LateJoinerOverUdpLoopbackInItsSessionOnly) {
  const uint32_t wire_id = test_domain_id();
  Domain d_server(wire_id, {.external_domain_id = wire_id, .extra_xml = {}});
  Domain d_observer(wire_id + 100, {.external_domain_id = wire_id, .extra_xml = {}});
  const std::string session = test_session("late_udp");
  Participant server(d_server, session);
  Writer<MeshKeyframe> kf(server);
  ASSERT_EQ(kf.write(2, 1, keyframe(2, 30)), WriteStatus::kOk);

  Participant observer(d_observer, session);
  Participant stranger(d_observer, test_session("other"));
  Reader<MeshKeyframe> kr(observer);
  Reader<MeshKeyframe> kr_other(stranger);
  ASSERT_TRUE(eventually([&] { return kr.latest() != nullptr; }, 10s));
  EXPECT_EQ(kr.latest()->msg.step(), 30u);
  EXPECT_EQ(kr.latest()->msg.positions_size(), 300);
  EXPECT_EQ(kr.latest()->header.seat, 2u);
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(kr_other.latest(), nullptr);
  EXPECT_EQ(kf.matched_readers(), 1u);
}

TEST_F(TransportTest, SessionsArePartitions) {
  Domain domain(test_domain_id());
  Participant a_server(domain, test_session("A"));
  Participant a_client(domain, test_session("A"));
  Participant b_client(domain, test_session("B"));
  Writer<SessionStatus> w(a_server);
  Reader<SessionStatus> in_a(a_client);
  Reader<SessionStatus> in_b(b_client);
  ASSERT_TRUE(w.wait_for_readers(1, 5s));
  SessionStatus s;
  s.set_session("A");
  ASSERT_EQ(w.write(0, 1, s), WriteStatus::kOk);
  ASSERT_TRUE(eventually([&] { return in_a.latest() != nullptr; }));
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(in_b.latest(), nullptr);
  EXPECT_EQ(in_b.matched_writers(), 0u);
  EXPECT_EQ(w.matched_readers(), 1u);
}

// Sends envelopes the typed Writer would refuse: through RawWriter, and for the oversized one a
// plain Cyclone writer (RawWriter enforces the cap too). The latter is created in the Domain made
// above, so it uses the same loopback config.
TEST_F(TransportTest, BadEnvelopesAreDroppedAndCounted) {
  Domain domain(test_domain_id());
  const std::string session = test_session("drops");
  Participant rx(domain, session);
  Participant tx(domain, session);
  std::atomic<int> callbacks{0};
  Reader<ToolCommand> reader(rx, {.seat = std::nullopt, .on_sample = [&](const auto& s) {
                                    EXPECT_EQ(s.header.seat, 100u) << "only the good one";
                                    callbacks.fetch_add(1);
                                  }});
  RawWriter raw(tx, Kind::kToolCommand);
  ASSERT_TRUE(raw.wait_for_readers(1, 5s));

  const auto send = [&](uint32_t key, uint32_t kind, const std::string& payload) {
    // Distinct keys: keep-last 1 is per instance, so no sample replaces another.
    EXPECT_EQ(raw.write({key, 1, 0, kind}, std::as_bytes(std::span<const char>(payload))),
              WriteStatus::kOk);
  };
  const auto tc = static_cast<uint32_t>(Kind::kToolCommand);
  std::string buf;

  send(1, tc, std::string("\x0a\xff\xff\xff\xff\x0f garbage", 14));  // malformed

  ToolCommand c = command(2, 1);
  c.set_version(kWireVersion + 1);
  ASSERT_TRUE(encode_payload_unstamped(c, buf));
  send(2, tc, buf);  // wrong version

  ASSERT_TRUE(encode_payload(command(3, 1), buf));
  send(3, static_cast<uint32_t>(Kind::kFeedback), buf);  // wrong kind

  c = command(4, 1);
  c.mutable_position()->set_y(std::numeric_limits<double>::infinity());
  ASSERT_TRUE(encode_payload(c, buf));
  send(4, tc, buf);  // non-finite

  ASSERT_TRUE(encode_payload(command(99, 1), buf));
  send(5, tc, buf);  // seat in message != key

  {  // oversized, below the transport's own writer
    const dds_entity_t pp = dds_create_participant(domain.id(), nullptr, nullptr);
    ASSERT_GT(pp, 0);
    dds_qos_t* q = dds_create_qos();
    dds_qset_partition1(q, session.c_str());
    const dds_entity_t pub = dds_create_publisher(pp, q, nullptr);
    dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
    // ToolCommand's ownership and liveliness (topics.h): a writer without them does not match.
    dds_qset_ownership(q, DDS_OWNERSHIP_EXCLUSIVE);
    dds_qset_liveliness(q, DDS_LIVELINESS_MANUAL_BY_TOPIC, DDS_MSECS(kCommandLeaseMs));
    const dds_entity_t topic =
        dds_create_topic(pp, &hvss_Envelope_desc,
                         std::string(kind_info(Kind::kToolCommand).topic).c_str(), q, nullptr);
    const dds_entity_t w = dds_create_writer(pub, topic, q, nullptr);
    dds_delete_qos(q);
    ASSERT_GT(w, 0);
    ASSERT_TRUE(eventually([&] {
      dds_publication_matched_status_t st{};
      dds_get_publication_matched_status(w, &st);
      return st.current_count >= 1;
    }));
    std::string big(kind_info(Kind::kToolCommand).max_payload_bytes + 1, '\0');
    hvss_Envelope env{};
    env.seat = 6;
    env.seq = 1;
    env.send_stamp_ns = monotonic_ns();
    env.kind = tc;
    env.payload._length = env.payload._maximum = static_cast<uint32_t>(big.size());
    env.payload._buffer = reinterpret_cast<uint8_t*>(big.data());
    env.payload._release = false;
    EXPECT_EQ(dds_write(w, &env), DDS_RETCODE_OK);
    dds_delete(pp);
  }

  ASSERT_TRUE(encode_payload(command(100, 1), buf));
  send(100, tc, buf);  // the one good sample

  ASSERT_TRUE(eventually([&] { return reader.drops().total() >= 6 && reader.delivered() >= 1; }))
      << "drops " << reader.drops().total() << " delivered " << reader.delivered();
  std::this_thread::sleep_for(50ms);
  const DropCounts d = reader.drops();
  EXPECT_EQ(d[DropReason::kMalformed], 1u);
  EXPECT_EQ(d[DropReason::kWrongVersion], 1u);
  EXPECT_EQ(d[DropReason::kWrongKind], 1u);
  EXPECT_EQ(d[DropReason::kNonFinite], 1u);
  EXPECT_EQ(d[DropReason::kInvalid], 1u);
  EXPECT_EQ(d[DropReason::kOversized], 1u);
  EXPECT_EQ(reader.delivered(), 1u);
  EXPECT_EQ(callbacks.load(), 1);
  ASSERT_NE(reader.latest(), nullptr);
  EXPECT_EQ(reader.latest()->header.seat, 100u);
}

}  // namespace
}  // namespace hvss::transport
