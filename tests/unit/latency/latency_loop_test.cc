// Pins the verdicts of the latency experiment (docs/LATENCY.md) at a few points of the sweep: the
// in-process closed loop of bench/hvss_bench/latency_loop.h (simulated PHANToM + hand, the client's
// servo tick, delay lines both ways, the real kidney Simulation) on a virtual clock. Deterministic:
// the same case gives the same numbers on every machine, so the thresholds below are not timing
// bands. A short stretch of press_tumour (touch, press, start of the stroke) keeps each run to
// about a second of CPU.

#include "bench/hvss_bench/latency_loop.h"
#include "common/scene/scene_loader.h"
#include "common/scene/scene_meshes.h"

#include <gtest/gtest.h>

#include <cmath>

#include <string>

namespace hvss::bench {
namespace {

// Loaded per test (a few tens of ms): no state shared between tests.
class LatencyLoopTest : public testing::Test {
 protected:
  LatencyRun run(Strategy s, double delay_ms, double jitter_ms = 0, double loss = 0) const {
    LatencyOptions o;
    o.start_s = 1.3;     // just above the tumour: contact begins at 1.5 s
    o.duration_s = 1.5;  // touch, press 5 mm, the first part of the stroke
    return run_latency_case(scene_, meshes_, {s, delay_ms * 1e-3, jitter_ms * 1e-3, loss}, o);
  }

  // The paper's pair with its literal (balance) springs, scenes/kidney_tumor_balance.pbtxt (the
  // springs give the local contact model an exact tangent).
  v1::Scene scene_ =
      scene::load_scene(std::string(HVSS_SOURCE_DIR) + "/scenes/kidney_tumor_balance.pbtxt");
  scene::SceneMeshes meshes_ = scene::load_scene_meshes(scene_);
};

// What holds for any compiler and flags: every strategy's device force finite and below the
// map's 2 N ceiling on every tick, at 50 ms with jitter and loss. The verdicts below are
// deterministic for one build, but a chaotic closed loop: another compiler's rounding (the
// sanitizer builds are clang -O2) moves their energies near the tolerance, so the sanitizer
// stages run this case and the Release stage the verdicts (CMakePresets.json, asan).
TEST_F(LatencyLoopTest, EveryStrategyRendersAFiniteBoundedForce) {
  for (const Strategy s : {Strategy::naive, Strategy::local_model, Strategy::local_model_guard}) {
    const auto r = run(s, 50, 10, 0.05);
    ASSERT_EQ(r.device_force.size(), 1500u);
    for (const auto& f : r.device_force) {
      ASSERT_TRUE(f.allFinite());
      ASSERT_LE(f.norm(), 2.0 + 1e-9);
    }
    EXPECT_GT(r.peak_force_n, 0.1);  // the contact is felt
  }
}

TEST_F(LatencyLoopTest, GuardedLocalModelStaysBoundedAndPassiveAt50ms) {
  const auto r = run(Strategy::local_model_guard, 50);
  EXPECT_TRUE(r.stable) << r.reason;
  EXPECT_GT(r.peak_force_n, 0.1);  // the contact is felt
  EXPECT_LT(r.peak_force_n, 2.0);  // below the map's ceiling: bounded
  // The guard keeps the port passive: it never gave back net energy (the observer's residue
  // within one tick's force times velocity change is all the dip it allows).
  EXPECT_GE(r.energy_j, -1e-6);
  EXPECT_GE(r.min_energy_j, -1e-4);
  EXPECT_EQ(r.device_force.size(), 1500u);
}

TEST_F(LatencyLoopTest, GuardedLocalModelStaysPassiveAt200ms) {
  const auto r = run(Strategy::local_model_guard, 200);
  EXPECT_TRUE(r.stable) << r.reason;
  EXPECT_GE(r.energy_j, -1e-6);
  EXPECT_LT(r.peak_force_n, 2.0);
}

// The sweep's worst case (docs/LATENCY.md): 400 ms round trip, 40 ms jitter (models arrive in
// bursts and gaps, each far out of date), 5 % bursty loss both ways, on the touch and press.
// Bounded, and passive by the running energy on this stretch, but the tool bounces once (two
// contact episodes): the floor "no jolt" is not met there (docs/LATENCY.md).
TEST_F(LatencyLoopTest, GuardedLocalModelAt200msWithJitterAndLossIsBoundedAndBouncesOnce) {
  const auto r = run(Strategy::local_model_guard, 200, 40, 0.05);
  EXPECT_TRUE(r.stable) << r.reason;
  EXPECT_LE(r.contact_episodes, 2);
  EXPECT_LE(r.force_swings, VerdictRules{}.max_swings);
  EXPECT_LT(r.peak_force_n, 2.0);
  EXPECT_GT(r.peak_force_n, 0.1);
  EXPECT_GE(r.energy_j, -1e-6);      // the final energy: dissipated by the end
  EXPECT_GE(r.min_energy_j, -1e-4);  // the running energy
}

// 50 ms with the sweep's 10 ms jitter, the whole path as the sweep runs it (docs/LATENCY.md).
// Measured: force RMS error 0.15 of the 0-ms run's peak (0.53 of the in-contact RMS force, the
// issue's floor is 0.10), running energy down to -1.2e-4 J, final energy positive: bounded and
// dissipative by the end, not passive throughout. The bounds pin that with a margin, so a change
// that makes it worse shows here. What keeps the error this low is the commonForce estimator's
// mode hysteresis; its negative controls are deterministic:
//   CommonForceEstimator.PlainModeHopsBetweenTwoEqualHumps,
//   ServoLoop.MapGainIsContinuousAndHoldsBetweenTwoForceHumps.
TEST_F(LatencyLoopTest, GuardedLocalModelAt50msWithJitterStaysNearTheReference) {
  LatencyOptions o;  // the sweep's: whole path, seed 1, the client's default hysteresis
  const auto ref = run_latency_case(scene_, meshes_, {Strategy::local_model_guard, 0, 0, 0}, o);
  const auto r = run_latency_case(scene_, meshes_, {Strategy::local_model_guard, 0.05, 0.01, 0}, o);
  EXPECT_LT(r.peak_force_n, 2.0);
  EXPECT_GE(r.energy_j, 0.0);
  EXPECT_GE(r.min_energy_j, -3e-4);
  EXPECT_LT(rms_error_rel(r.device_force, ref.device_force), 0.18);
  EXPECT_LT(rms_error_contact_rel(r.device_force, ref.device_force), 0.65);
}

// The naive strategy's failure point (without jitter): passive at 10 ms, net energy generation
// at 100 ms (on the held contact surface it already generates some at 20 ms). The energy comes
// back on the withdrawal, so these two runs go on to the end of the path.
TEST_F(LatencyLoopTest, NaiveHoldIsPassiveAt10msAndGeneratesEnergyAt100ms) {
  LatencyOptions o;
  o.start_s = 1.3;
  const auto ok = run_latency_case(scene_, meshes_, {Strategy::naive, 0.01, 0, 0}, o);
  EXPECT_TRUE(ok.stable) << ok.reason;
  EXPECT_GT(ok.energy_j, 0.0);
  const auto bad = run_latency_case(scene_, meshes_, {Strategy::naive, 0.1, 0, 0}, o);
  EXPECT_FALSE(bad.stable);
  EXPECT_NE(bad.reason.find("energy"), std::string::npos) << bad.reason;
  EXPECT_LT(bad.energy_j, -1e-4);
}

// A 0-ms touch on the 500 Hz penalty scene (tens of mN of contact force, so the map's gain
// reaches ~10; docs/LATENCY.md). A client with a stepping map gain, the map's slope times the
// model's stiffness far above the device's, and the frozen-tissue tangent as the model's stiffness
// bounces on the tumour; the default client renders the same touch with at most a press and a
// release, while that configuration, same loop, swings.
TEST(LatencyRegression, ZeroDelayTouchOnThePenaltySceneDoesNotBounce) {
  const auto scene =
      scene::load_scene(std::string(HVSS_SOURCE_DIR) + "/scenes/kidney_tumor_500hz_penalty.pbtxt");
  const auto meshes = scene::load_scene_meshes(scene);
  LatencyOptions o;
  o.start_s = 1.3;
  o.duration_s = 1.5;
  const LatencyCase c{Strategy::local_model_guard, 0, 0, 0};
  const auto fixed = run_latency_case(scene, meshes, c, o);
  EXPECT_TRUE(fixed.stable) << fixed.reason;
  EXPECT_LE(fixed.force_swings, 3);
  o.common_force_follow_s = 0;
  o.limit_rendered_stiffness = false;
  o.stiffness_source = "method";
  // The blender's 32-tick box of clamped forces damps part of this bounce by itself (5 swings),
  // so the negative control takes a shorter box, 8 ticks, to show what the judge sees in that
  // configuration.
  o.model_fade_ticks = 8;
  const auto old = run_latency_case(scene, meshes, c, o);
  EXPECT_GE(old.force_swings, 8);  // the negative control: the judge sees the bouncing
}

TEST(LatencyMetrics, RmsErrorIsRelativeToTheReferencePeak) {
  const std::vector<Eigen::Vector3d> ref{{0, 0, 0}, {0, 0, 2}};
  const std::vector<Eigen::Vector3d> run{{0, 0, 1}, {0, 0, 1}};
  EXPECT_DOUBLE_EQ(rms_error_rel(run, ref), 0.5);  // rms 1 N over a 2 N peak
  EXPECT_DOUBLE_EQ(rms_error_rel(ref, ref), 0.0);
}

// In contact only: the free-space ticks (reference below 2 % of its peak) do not dilute it, and
// it is relative to the reference's RMS force over the contact, not its peak.
TEST(LatencyMetrics, InContactErrorIsRelativeToTheInContactRmsForce) {
  const std::vector<Eigen::Vector3d> ref{{0, 0, 0}, {0, 0, 0}, {0, 0, 1}, {0, 0, 3}};
  const std::vector<Eigen::Vector3d> run{{0, 0, 0}, {0, 0, 0}, {0, 0, 2}, {0, 0, 3}};
  // error RMS sqrt(1 / 2) over RMS force sqrt(10 / 2)
  EXPECT_DOUBLE_EQ(rms_error_contact_rel(run, ref), std::sqrt(1.0 / 10.0));
  EXPECT_DOUBLE_EQ(rms_error_rel(run, ref), 0.5 / 3.0);  // whole run: sqrt(1 / 4) over 3 N
  EXPECT_DOUBLE_EQ(rms_error_contact_rel(ref, ref), 0.0);
  EXPECT_DOUBLE_EQ(rms_error_contact_rel(run, {{0, 0, 0}, {0, 0, 0}}), 0.0);  // no contact
}

}  // namespace
}  // namespace hvss::bench
