// Smooth step: Algorithm II as printed (jumps) and as intended (one increment per tick).
#include "common/haptics/force_smoother.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <type_traits>
#include <vector>

#include <gtest/gtest.h>

namespace hvss::haptics {
namespace {

using Eigen::Vector3d;

static_assert(std::is_copy_constructible_v<ForceSmoother> &&
                  std::is_copy_assignable_v<ForceSmoother>,
              "a plain value for the servo loop");

constexpr double kSlack = 1e-12;  // rounding allowance on per-tick bounds

TEST(PrintedAlgorithmII, JumpsStraightToTheTarget) {
  // The printed while loop does all stepAmount increments in one call: a step discontinuity.
  PrintedAlgorithmIIState state;
  const Vector3d response(1.5, -0.5, 0.25);
  EXPECT_EQ(printed_algorithm_ii(state, Vector3d::Zero(), 64), Vector3d::Zero());
  const Vector3d first = printed_algorithm_ii(state, response, 64);
  EXPECT_TRUE(first.isApprox(response, 1e-12));     // whole change in one tick
  EXPECT_GT(first.norm(), 0.99 * response.norm());  // vs |response|/64 intended
  EXPECT_EQ(state.step, 64);
  EXPECT_EQ(printed_algorithm_ii(state, response, 64), first);  // and then nothing happens
}

TEST(ForceSmoother, OneBoundedIncrementPerTickAndReachesTheTargetAfterStepAmountTicks) {
  constexpr int kSteps = 64;
  ForceSmoother smoother(kSteps);
  const Vector3d target(1.5, -0.5, 0.25);
  EXPECT_TRUE(smoother.submit(target));
  EXPECT_EQ(smoother.output(), Vector3d::Zero());  // submit does not move the output
  Vector3d previous = Vector3d::Zero();
  for (int tick = 1; tick <= kSteps; ++tick) {
    const Vector3d out = smoother.tick();
    EXPECT_LE((out - previous).norm(), target.norm() / kSteps * (1 + kSlack)) << tick;
    EXPECT_TRUE(out.isApprox(target * tick / kSteps, 1e-12)) << tick;  // linear ramp
    if (tick < kSteps) {
      EXPECT_NE(out, target);
    }
    previous = out;
  }
  EXPECT_EQ(smoother.output(), target);  // exactly, no rounding drift
  EXPECT_EQ(smoother.remaining_steps(), 0);
  EXPECT_EQ(smoother.tick(), target);  // settled
}

TEST(ForceSmoother, RestartsFromTheCurrentOutputMidRamp) {
  constexpr int kSteps = 64;
  ForceSmoother smoother(kSteps);
  smoother.submit(Vector3d(2.0, 0.0, 0.0));
  for (int i = 0; i < 20; ++i) smoother.tick();
  const Vector3d here = smoother.output();
  EXPECT_TRUE(here.isApprox(Vector3d(2.0 * 20 / kSteps, 0, 0)));
  const Vector3d second(-1.0, 1.0, 0.0);
  EXPECT_TRUE(smoother.submit(second));
  EXPECT_TRUE(smoother.step_force().isApprox((second - here) / kSteps));
  const Vector3d next = smoother.tick();
  EXPECT_TRUE(next.isApprox(here + (second - here) / kSteps));  // no jump
  for (int i = 1; i < kSteps; ++i) smoother.tick();
  EXPECT_EQ(smoother.output(), second);
}

TEST(ForceSmoother, RepeatedResponseDoesNotRestart) {
  // Algorithm II restarts only when the response changes ("if responseForce != GetForceFromCR()").
  ForceSmoother smoother(64);
  const Vector3d target(0.0, 0.0, 1.0);
  smoother.submit(target);
  for (int i = 0; i < 10; ++i) smoother.tick();
  EXPECT_FALSE(smoother.submit(target));
  EXPECT_EQ(smoother.remaining_steps(), 54);
  for (int i = 0; i < 54; ++i) smoother.tick();
  EXPECT_EQ(smoother.output(), target);
}

TEST(ForceSmoother, IgnoresNonFiniteResponses) {
  ForceSmoother smoother(8, Vector3d(1, 1, 1));
  EXPECT_FALSE(smoother.submit(Vector3d(std::numeric_limits<double>::quiet_NaN(), 0, 0)));
  EXPECT_FALSE(smoother.submit(Vector3d(0, std::numeric_limits<double>::infinity(), 0)));
  EXPECT_EQ(smoother.tick(), Vector3d(1, 1, 1));
}

// Runs the smoother against a response stream and checks every tick's change against the bound
// of the ramp in force at that tick.
void expect_continuous(ForceSmoother& smoother, const std::vector<int>& arrival_ticks,
                       const std::vector<Vector3d>& responses, int ticks) {
  std::size_t next = 0;
  Vector3d previous = smoother.output();
  double bound = 0.0;
  double largest_change = 0.0;
  double largest_response_jump = 0.0;
  for (int t = 0; t < ticks; ++t) {
    while (next < arrival_ticks.size() && arrival_ticks[next] == t) {
      if (next > 0) {
        largest_response_jump =
            std::max(largest_response_jump, (responses[next] - responses[next - 1]).norm());
      }
      if (smoother.submit(responses[next])) {
        bound = (responses[next] - smoother.output()).norm() / smoother.step_amount();
      }
      ++next;
    }
    const Vector3d out = smoother.tick();
    const double change = (out - previous).norm();
    // Absolute slack: the difference of two outputs of size ~1 N carries ~1e-16 N of rounding.
    ASSERT_LE(change, bound * (1 + kSlack) + 1e-12) << "tick " << t;
    largest_change = std::max(largest_change, change);
    previous = out;
  }
  // The output moves far less per tick than the response stream does per arrival.
  EXPECT_LT(largest_change, largest_response_jump / 8);
}

TEST(ForceSmoother, ContinuousWithA500HzServer) {
  // A response every 2 ticks: a 1 Hz press with a 1.5 N step at 0.5 s, and solver noise.
  ForceSmoother smoother;
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.05);
  std::vector<int> ticks;
  std::vector<Vector3d> responses;
  for (int t = 0; t < 2000; t += 2) {
    const double s = t * 1e-3;
    const double z = 0.5 * (1 - std::cos(2 * std::numbers::pi * s)) + (s > 0.5 ? 1.5 : 0.0);
    ticks.push_back(t);
    responses.emplace_back(noise(rng), noise(rng), z + noise(rng));
  }
  expect_continuous(smoother, ticks, responses, 2100);
}

TEST(ForceSmoother, ContinuousWithIrregularArrivals) {
  ForceSmoother smoother(80);
  std::mt19937 rng(9);
  std::uniform_int_distribution<int> gap(1, 40);
  std::uniform_real_distribution<double> force(-2.0, 2.0);
  std::vector<int> ticks;
  std::vector<Vector3d> responses;
  for (int t = 0; t < 5000; t += gap(rng)) {
    ticks.push_back(t);
    responses.emplace_back(force(rng), force(rng), force(rng));
  }
  expect_continuous(smoother, ticks, responses, 5200);
}

TEST(ForceSmoother, ActsAsAFirstOrderLagUnderFastUpdates) {
  // Responses every 2 ticks with the same (slightly perturbed, so each counts as new) target:
  // each restart covers 1/stepAmount of the gap per tick -> 1 - exp(-1) after stepAmount ticks.
  constexpr int kSteps = 64;
  ForceSmoother smoother(kSteps);
  for (int t = 0; t < kSteps; ++t) {
    if (t % 2 == 0) smoother.submit(Vector3d(1.0 + 1e-12 * t, 0, 0));
    smoother.tick();
  }
  EXPECT_NEAR(smoother.output().x(), 1 - std::exp(-1.0), 0.01);
}

TEST(ForceSmoother, ResetAndValidation) {
  ForceSmoother smoother(4);
  smoother.submit(Vector3d(1, 0, 0));
  smoother.tick();
  smoother.reset(Vector3d(0, 2, 0));
  EXPECT_EQ(smoother.output(), Vector3d(0, 2, 0));
  EXPECT_EQ(smoother.tick(), Vector3d(0, 2, 0));
  EXPECT_EQ(ForceSmoother().step_amount(), ForceSmoother::kDefaultStepAmount);
  EXPECT_THROW(ForceSmoother(0), std::invalid_argument);
  ForceSmoother one(1);  // stepAmount = 1: no smoothing, the target on the next tick
  one.submit(Vector3d(3, 0, 0));
  EXPECT_EQ(one.tick(), Vector3d(3, 0, 0));
}

}  // namespace
}  // namespace hvss::haptics
