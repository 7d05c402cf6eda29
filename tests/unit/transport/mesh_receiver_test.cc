// client/network/mesh_receiver.h: keyframes then deltas are applied; out-of-order, wrong-base
// and malformed deltas are rejected and counted, never applied; the next keyframe resynchronises.
#include <gtest/gtest.h>

#include "client/network/mesh_receiver.h"
#include "common/transport/mesh_codec.h"

#include <cmath>
#include <random>
#include <vector>

namespace hvss::client {
namespace {

constexpr double kScale = 1e-6, kThreshold = 1e-5;

// A small "server": truth positions, a closed-loop encoder and the messages it would send.
struct FakeServer {
  explicit FakeServer(std::size_t vertices) : truth(3 * vertices), encoder(kScale, kThreshold) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-0.03, 0.03);
    for (double& p : truth) p = u(rng);
  }
  hvss::v1::MeshKeyframe keyframe(uint64_t s) {
    step = s;
    hvss::v1::MeshKeyframe kf;
    transport::make_keyframe(2, "kidney", s, truth, kf);
    encoder.reset(kf);
    return kf;
  }
  // Moves the first third of the vertices, then the delta to the new state.
  hvss::v1::MeshDelta advance() {
    for (std::size_t i = 0; i < truth.size() / 3; ++i) truth[i] += motion(rng);
    hvss::v1::MeshDelta d;
    EXPECT_TRUE(encoder.encode(++step, truth, d));
    return d;
  }
  std::vector<double> truth;
  transport::MeshDeltaEncoder encoder;
  uint64_t step = 0;
  std::mt19937 rng{11};
  std::normal_distribution<double> motion{0, 3e-5};
};

double max_error(const std::vector<double>& a, const std::vector<double>& b) {
  double e = 0;
  for (std::size_t i = 0; i < a.size(); ++i) e = std::max(e, std::abs(a[i] - b[i]));
  return e;
}

std::size_t rejected(const MeshReceiver& r, MeshResult why) {
  return r.stats().deltas_rejected[static_cast<std::size_t>(why)];
}

TEST(MeshReceiver, KeyframeThenDeltasTrackTheServerWithinTheBound) {
  FakeServer server(300);
  MeshReceiver r;
  ASSERT_EQ(r.on_keyframe(server.keyframe(0)), MeshResult::kApplied);
  for (int i = 0; i < 200; ++i) ASSERT_EQ(r.on_delta(server.advance()), MeshResult::kApplied);
  const ReceivedMesh* m = r.mesh(2);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->object, "kidney");
  EXPECT_EQ(m->step, 200u);
  EXPECT_TRUE(m->in_sync);
  EXPECT_EQ(m->vertex_count, 300u);
  // Exactly what the encoder believes the receiver holds, and within max(scale/2, threshold) of
  // the truth (mesh_codec.h), however long the chain.
  EXPECT_EQ(m->positions, server.encoder.receiver_state());
  EXPECT_LE(max_error(m->positions, server.truth), std::max(kScale / 2, kThreshold) + 1e-12);
  EXPECT_EQ(r.stats().deltas_applied, 200u);
  EXPECT_EQ(r.stats().deltas_rejected_total(), 0u);
}

TEST(MeshReceiver, DeltaBeforeAnyKeyframeIsRejected) {
  FakeServer server(30);
  server.keyframe(0);
  MeshReceiver r;
  EXPECT_EQ(r.on_delta(server.advance()), MeshResult::kNoKeyframe);
  EXPECT_EQ(r.mesh(2), nullptr);
  EXPECT_EQ(rejected(r, MeshResult::kNoKeyframe), 1u);
}

TEST(MeshReceiver, DuplicateAndOldDeltasAreOutOfOrderAndChangeNothing) {
  FakeServer server(30);
  MeshReceiver r;
  r.on_keyframe(server.keyframe(0));
  const auto d1 = server.advance();
  const auto d2 = server.advance();
  ASSERT_EQ(r.on_delta(d1), MeshResult::kApplied);
  ASSERT_EQ(r.on_delta(d2), MeshResult::kApplied);
  const auto before = r.mesh(2)->positions;
  EXPECT_EQ(r.on_delta(d2), MeshResult::kOutOfOrder);  // duplicate
  EXPECT_EQ(r.on_delta(d1), MeshResult::kOutOfOrder);  // older
  EXPECT_EQ(r.mesh(2)->positions, before);
  EXPECT_TRUE(r.mesh(2)->in_sync);  // nothing was lost: the chain goes on
  EXPECT_EQ(r.on_delta(server.advance()), MeshResult::kApplied);
  EXPECT_EQ(rejected(r, MeshResult::kOutOfOrder), 2u);
}

TEST(MeshReceiver, LostDeltaGivesWrongBaseThenWaitsForTheNextKeyframe) {
  FakeServer server(30);
  MeshReceiver r;
  r.on_keyframe(server.keyframe(0));
  ASSERT_EQ(r.on_delta(server.advance()), MeshResult::kApplied);
  server.advance();  // lost on the way
  const auto before = r.mesh(2)->positions;
  EXPECT_EQ(r.on_delta(server.advance()), MeshResult::kWrongBase);
  EXPECT_FALSE(r.mesh(2)->in_sync);
  EXPECT_EQ(r.mesh(2)->positions, before);
  // Later deltas chain onto the lost one: not applicable until a keyframe.
  EXPECT_EQ(r.on_delta(server.advance()), MeshResult::kNoKeyframe);
  EXPECT_EQ(r.mesh(2)->step, 1u);

  ASSERT_EQ(r.on_keyframe(server.keyframe(server.step + 1)), MeshResult::kApplied);
  EXPECT_TRUE(r.mesh(2)->in_sync);
  EXPECT_EQ(r.stats().resyncs, 1u);
  for (int i = 0; i < 5; ++i) ASSERT_EQ(r.on_delta(server.advance()), MeshResult::kApplied);
  EXPECT_LE(max_error(r.mesh(2)->positions, server.truth), kThreshold + 1e-12);
  EXPECT_EQ(rejected(r, MeshResult::kWrongBase), 1u);
  EXPECT_EQ(rejected(r, MeshResult::kNoKeyframe), 1u);
}

TEST(MeshReceiver, MalformedDeltasAreNeverApplied) {
  FakeServer server(30);
  MeshReceiver r;
  r.on_keyframe(server.keyframe(0));
  auto good = server.advance();
  ASSERT_GT(good.indices_size(), 1);
  const auto before = r.mesh(2)->positions;

  std::vector<hvss::v1::MeshDelta> bad(7, good);
  bad[0].set_indices(good.indices_size() - 1, 30);  // out of range (30 vertices)
  bad[1].set_indices(1, good.indices(0));           // not strictly increasing
  bad[2].add_displacements(1);                      // 3 per index broken
  bad[3].set_scale_m(0);                            // no scale
  bad[4].set_scale_m(std::nan(""));                 // NaN scale
  bad[5].set_step(good.base_step());                // step <= base_step
  bad[6].set_object("tumour");                      // another object under this id
  for (std::size_t i = 0; i < bad.size(); ++i) {
    EXPECT_EQ(r.on_delta(bad[i]), MeshResult::kMalformed) << i;
    EXPECT_EQ(r.mesh(2)->positions, before) << i;
  }
  EXPECT_EQ(rejected(r, MeshResult::kMalformed), bad.size());
  // The delta the state waited for was broken: the chain cannot go on.
  EXPECT_FALSE(r.mesh(2)->in_sync);
  EXPECT_EQ(r.on_delta(good), MeshResult::kNoKeyframe);
  EXPECT_EQ(r.on_keyframe(server.keyframe(server.step + 1)), MeshResult::kApplied);
  EXPECT_EQ(r.on_delta(server.advance()), MeshResult::kApplied);
}

TEST(MeshReceiver, StaleKeyframeIsIgnoredWhileInSync) {
  FakeServer server(30);
  MeshReceiver r;
  const auto kf0 = server.keyframe(0);
  r.on_keyframe(kf0);
  for (int i = 0; i < 3; ++i) r.on_delta(server.advance());
  const auto before = r.mesh(2)->positions;
  // E.g. the transient-local copy arriving after live deltas moved the state on.
  EXPECT_EQ(r.on_keyframe(kf0), MeshResult::kOutOfOrder);
  EXPECT_EQ(r.mesh(2)->positions, before);
  EXPECT_EQ(r.mesh(2)->step, 3u);
}

TEST(MeshReceiver, KeyframeOfAnotherShapeIsMalformed) {
  FakeServer server(30);
  MeshReceiver r;
  r.on_keyframe(server.keyframe(0));
  auto kf = server.keyframe(5);
  kf.set_vertex_count(29);  // sizes disagree
  EXPECT_EQ(r.on_keyframe(kf), MeshResult::kMalformed);
  kf = server.keyframe(6);
  kf.mutable_positions()->RemoveLast();
  kf.mutable_positions()->RemoveLast();
  kf.mutable_positions()->RemoveLast();
  kf.set_vertex_count(29);  // consistent, but the object's topology has 30 vertices
  EXPECT_EQ(r.on_keyframe(kf), MeshResult::kMalformed);
  kf = server.keyframe(7);
  kf.set_positions(4, std::nanf(""));
  EXPECT_EQ(r.on_keyframe(kf), MeshResult::kMalformed);
  EXPECT_EQ(r.mesh(2)->step, 0u);
  EXPECT_EQ(r.stats().keyframes_rejected[static_cast<std::size_t>(MeshResult::kMalformed)], 3u);
}

TEST(MeshReceiver, ObjectsAreIndependent) {
  FakeServer a(20), b(40);
  MeshReceiver r;
  auto kfa = a.keyframe(0);
  auto kfb = b.keyframe(0);
  kfb.set_object_id(7);
  kfb.set_object("tumour");
  r.on_keyframe(kfa);
  r.on_keyframe(kfb);
  a.advance();
  EXPECT_EQ(r.on_delta(a.advance()), MeshResult::kWrongBase);  // a lost one delta
  auto db = b.advance();
  db.set_object_id(7);
  db.set_object("tumour");
  EXPECT_EQ(r.on_delta(db), MeshResult::kApplied);  // b is unaffected
  EXPECT_FALSE(r.mesh(2)->in_sync);
  EXPECT_TRUE(r.mesh(7)->in_sync);
  EXPECT_EQ(r.meshes().size(), 2u);
}

}  // namespace
}  // namespace hvss::client
