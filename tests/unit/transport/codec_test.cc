// Encode/decode/check of wire payloads without DDS.
#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>
#include <spdlog/sinks/ringbuffer_sink.h>
#include <spdlog/spdlog.h>

#include "common/log/logging.h"
#include "common/transport/codec.h"

namespace hvss::transport {
namespace {

using hvss::v1::Feedback;
using hvss::v1::MeshDelta;
using hvss::v1::MeshKeyframe;
using hvss::v1::ToolCommand;

EnvelopeHeader header(Kind k, uint32_t seat) { return {seat, 7, 123, static_cast<uint32_t>(k)}; }

std::span<const std::byte> bytes(const std::string& s) {
  return std::as_bytes(std::span<const char>(s));
}

ToolCommand command(uint32_t seat) {
  ToolCommand c;
  c.set_seat(seat);
  c.set_seq(7);
  c.mutable_position()->set_x(0.01);
  c.mutable_orientation()->set_w(1);
  return c;
}

TEST(Codec, EncodeStampsVersionWhateverTheMessageSays) {
  ToolCommand c = command(2);
  c.set_version(99);
  std::string buf;
  ASSERT_TRUE(encode_payload(c, buf));
  ToolCommand out;
  EXPECT_FALSE(decode_payload(header(Kind::kToolCommand, 2), bytes(buf), out));
  EXPECT_EQ(out.version(), kWireVersion);
  EXPECT_EQ(out.seat(), 2u);
  EXPECT_DOUBLE_EQ(out.position().x(), 0.01);
}

TEST(Codec, UnstampedWrongVersionIsDropped) {
  ToolCommand c = command(2);
  c.set_version(kWireVersion + 1);
  std::string buf;
  ASSERT_TRUE(encode_payload_unstamped(c, buf));
  ToolCommand out;
  EXPECT_EQ(decode_payload(header(Kind::kToolCommand, 2), bytes(buf), out),
            DropReason::kWrongVersion);
  c.clear_version();  // version 0: an unversioned sender
  ASSERT_TRUE(encode_payload_unstamped(c, buf));
  EXPECT_EQ(decode_payload(header(Kind::kToolCommand, 2), bytes(buf), out),
            DropReason::kWrongVersion);
}

TEST(Codec, GarbageIsMalformed) {
  const std::string junk = "\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff";
  ToolCommand out;
  EXPECT_EQ(decode_payload(header(Kind::kToolCommand, 0), bytes(junk), out),
            DropReason::kMalformed);
}

// A string field with invalid UTF-8 fails proto3's parse: the message is dropped as malformed
// (and counted by the reader), and libprotobuf's own per-message ERROR line is sent to spdlog at
// debug level instead of stderr, so a malformed peer cannot flood the log (common/log).
TEST(Codec, InvalidUtf8IsMalformedAndProtobufsLineIsDebugOnly) {
  hvss::log::configure("info");
  auto ring = std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(16);
  spdlog::default_logger()->sinks().push_back(ring);
  spdlog::default_logger()->set_level(spdlog::level::debug);

  hvss::v1::SessionStatus status;
  status.set_session("ok");
  std::string buf;
  ASSERT_TRUE(encode_payload(status, buf));
  const auto at = buf.find("ok");
  ASSERT_NE(at, std::string::npos);
  buf[at] = '\xff';  // not UTF-8
  hvss::v1::SessionStatus out;
  EXPECT_EQ(decode_payload(header(Kind::kSessionStatus, 0), bytes(buf), out),
            DropReason::kMalformed);

  const auto lines = ring->last_raw();
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines.back().level, spdlog::level::debug);
  EXPECT_NE(std::string(lines.back().payload.data(), lines.back().payload.size()).find("UTF-8"),
            std::string::npos);
  spdlog::default_logger()->sinks().pop_back();
  spdlog::default_logger()->set_level(spdlog::level::info);
}

TEST(Codec, OversizedIsNotParsed) {
  const std::string big(kind_info(Kind::kToolCommand).max_payload_bytes + 1, '\0');
  ToolCommand out;
  EXPECT_EQ(decode_payload(header(Kind::kToolCommand, 0), bytes(big), out), DropReason::kOversized);
}

TEST(Codec, WrongKind) {
  std::string buf;
  ASSERT_TRUE(encode_payload(command(0), buf));
  ToolCommand out;
  EXPECT_EQ(decode_payload(header(Kind::kFeedback, 0), bytes(buf), out), DropReason::kWrongKind);
}

TEST(Codec, NonFiniteAtAnyDepthIsDropped) {
  std::string buf;
  Feedback out;
  const auto h = header(Kind::kFeedback, 1);
  for (double bad :
       {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
        -std::numeric_limits<double>::infinity()}) {
    Feedback f;
    f.set_seat(1);
    f.mutable_model()->set_valid(true);
    for (int i = 0; i < 9; ++i) f.mutable_model()->add_stiffness(i == 4 ? bad : -100.0);
    ASSERT_TRUE(encode_payload(f, buf));
    EXPECT_EQ(decode_payload(h, bytes(buf), out), DropReason::kNonFinite) << bad;

    Feedback g;
    g.set_seat(1);
    g.mutable_model()->mutable_reference_force()->set_z(bad);  // nested two levels
    ASSERT_TRUE(encode_payload(g, buf));
    EXPECT_EQ(decode_payload(h, bytes(buf), out), DropReason::kNonFinite) << bad;
  }
  MeshKeyframe k;  // floats too
  k.set_vertex_count(1);
  k.add_positions(0);
  k.add_positions(std::numeric_limits<float>::quiet_NaN());
  k.add_positions(0);
  ASSERT_TRUE(encode_payload(k, buf));
  MeshKeyframe kout;
  EXPECT_EQ(decode_payload(header(Kind::kMeshKeyframe, 0), bytes(buf), kout),
            DropReason::kNonFinite);
}

TEST(Codec, StructureChecks) {
  std::string buf;
  ToolCommand c;
  EXPECT_EQ(check_message(command(3), header(Kind::kToolCommand, 4)), DropReason::kWrongVersion);
  ASSERT_TRUE(encode_payload(command(3), buf));
  EXPECT_EQ(decode_payload(header(Kind::kToolCommand, 4), bytes(buf), c), DropReason::kInvalid)
      << "seat in the message must equal the envelope key";

  Feedback f;
  f.set_seat(0);
  f.mutable_model()->set_valid(true);  // valid model needs 9 stiffness entries
  EXPECT_EQ(check_structure(f, header(Kind::kFeedback, 0)), DropReason::kInvalid);
  for (int i = 0; i < 9; ++i) f.mutable_model()->add_stiffness(0);
  EXPECT_EQ(check_structure(f, header(Kind::kFeedback, 0)), std::nullopt);

  MeshKeyframe k;
  k.set_vertex_count(2);
  k.add_positions(0);
  EXPECT_EQ(check_structure(k, header(Kind::kMeshKeyframe, 0)), DropReason::kInvalid);

  MeshDelta d;
  d.set_base_step(1);
  d.set_step(2);
  d.set_scale_m(1e-6);
  d.add_indices(5);
  d.add_indices(3);  // not increasing
  for (int i = 0; i < 6; ++i) d.add_displacements(1);
  EXPECT_EQ(check_structure(d, header(Kind::kMeshDelta, 0)), DropReason::kInvalid);
  d.set_indices(1, 6);
  EXPECT_EQ(check_structure(d, header(Kind::kMeshDelta, 0)), std::nullopt);
  d.set_scale_m(0);
  EXPECT_EQ(check_structure(d, header(Kind::kMeshDelta, 0)), DropReason::kInvalid);
  d.set_scale_m(1e-6);
  d.add_displacements(1);  // 7 != 3 * 2
  EXPECT_EQ(check_structure(d, header(Kind::kMeshDelta, 0)), DropReason::kInvalid);
}

TEST(Codec, TypicalSizesAreFarBelowCaps) {
  Feedback f;
  f.set_seat(1);
  f.set_command_seq(1u << 30);
  f.set_server_step(1u << 30);
  f.set_server_time_ns(int64_t{1} << 50);
  f.set_command_device_time_ns(int64_t{1} << 50);
  f.mutable_force()->set_x(0.5);
  auto* m = f.mutable_model();
  m->set_valid(true);
  for (int i = 0; i < 9; ++i) m->add_stiffness(-123.456);
  m->mutable_contact_point()->set_x(0.1);
  m->mutable_normal()->set_z(1);
  m->mutable_reference_position()->set_y(0.2);
  m->mutable_reference_force()->set_y(0.3);
  std::string buf;
  ASSERT_TRUE(encode_payload(f, buf));
  EXPECT_LT(buf.size(), kind_info(Kind::kFeedback).max_payload_bytes / 4) << buf.size();
  ToolCommand c = command(1);
  c.set_device_time_ns(int64_t{1} << 50);
  c.mutable_velocity()->set_x(0.1);
  ASSERT_TRUE(encode_payload(c, buf));
  EXPECT_LT(buf.size(), kind_info(Kind::kToolCommand).max_payload_bytes / 4) << buf.size();
}

TEST(Topics, TableMatchesDesignQos) {
  for (Kind k : {Kind::kToolCommand, Kind::kFeedback}) {
    EXPECT_FALSE(kind_info(k).qos.reliable);
    EXPECT_FALSE(kind_info(k).qos.transient_local);
    EXPECT_EQ(kind_info(k).qos.history_depth, 1);
  }
  EXPECT_TRUE(kind_info(Kind::kMeshDelta).qos.reliable);
  EXPECT_FALSE(kind_info(Kind::kMeshDelta).qos.transient_local);
  for (Kind k : {Kind::kMeshKeyframe, Kind::kSessionStatus}) {
    EXPECT_TRUE(kind_info(k).qos.reliable);
    EXPECT_TRUE(kind_info(k).qos.transient_local);
    EXPECT_EQ(kind_info(k).qos.history_depth, 1);
  }
  EXPECT_THROW(kind_info(static_cast<Kind>(0)), std::invalid_argument);
  EXPECT_THROW(kind_info(static_cast<Kind>(6)), std::invalid_argument);
}

}  // namespace
}  // namespace hvss::transport
