// Keyframe + closed-loop delta chain: the reconstruction error stays within scale / 2 (plus the
// keyframe's float rounding) after many deltas, and unchanged vertices are not sent.
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "common/transport/codec.h"
#include "common/transport/mesh_codec.h"

namespace hvss::transport {
namespace {

TEST(MeshCodec, DeltaChainErrorStaysBounded) {
  constexpr std::size_t kVerts = 500;
  constexpr double kScale = 1e-6;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  std::vector<double> truth(3 * kVerts);
  for (double& p : truth) p = u(rng);

  hvss::v1::MeshKeyframe kf;
  make_keyframe(3, "kidney", 10, truth, kf);
  std::vector<double> received = keyframe_positions(kf);
  const std::vector<double> kf_rounding = [&] {
    std::vector<double> e(truth.size());
    for (std::size_t i = 0; i < e.size(); ++i) e[i] = received[i] - truth[i];
    return e;
  }();

  MeshDeltaEncoder enc(kScale, kScale);
  enc.reset(kf);
  std::normal_distribution<double> step_noise(0, 2e-5);
  std::size_t sent = 0;
  for (uint64_t step = 11; step < 211; ++step) {
    for (std::size_t v = 0; v < 50; ++v) {  // only the first 50 vertices move
      for (int c = 0; c < 3; ++c) truth[3 * v + c] += step_noise(rng);
    }
    hvss::v1::MeshDelta d;
    ASSERT_TRUE(enc.encode(step, truth, d));
    EXPECT_EQ(check_structure(d, {3, 0, 0, static_cast<uint32_t>(Kind::kMeshDelta)}), std::nullopt);
    ASSERT_TRUE(apply_delta(d, received));
    sent += static_cast<std::size_t>(d.indices_size());
    EXPECT_LE(d.indices_size(), 50);
  }
  EXPECT_GT(sent, 0u);
  double worst_moving = 0, worst_still = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const double e = std::abs(received[i] - truth[i]);
    if (i < 150) {
      worst_moving = std::max(worst_moving, e);
    } else {
      worst_still = std::max(worst_still, std::abs(e - std::abs(kf_rounding[i])));
    }
    EXPECT_DOUBLE_EQ(received[i], enc.receiver_state()[i]);
  }
  // Moving vertices: within the threshold (>= scale / 2) of the truth after 200 deltas.
  EXPECT_LE(worst_moving, kScale + 1e-12);
  EXPECT_EQ(worst_still, 0.0);
}

TEST(MeshCodec, RejectsStaleStepAndBadIndex) {
  std::vector<double> p(9, 0.0);
  hvss::v1::MeshKeyframe kf;
  make_keyframe(0, "o", 5, p, kf);
  MeshDeltaEncoder enc(1e-6, 1e-6);
  enc.reset(kf);
  hvss::v1::MeshDelta d;
  EXPECT_FALSE(enc.encode(5, p, d));
  p[4] = 1e-3;
  ASSERT_TRUE(enc.encode(6, p, d));
  ASSERT_EQ(d.indices_size(), 1);
  EXPECT_EQ(d.indices(0), 1u);
  EXPECT_EQ(d.displacements(1), 1000);
  std::vector<double> small(3, 0.0);
  EXPECT_FALSE(apply_delta(d, small));
}

}  // namespace
}  // namespace hvss::transport
