#include "client/servo/force_safety.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace {

using hvss::servo::ForceSafety;

TEST(ForceSafety, NonFiniteGoesToZeroAtOnce) {
  ForceSafety safety({7.9, 100.0, 1e-3});
  safety.apply({0, 3, 0});
  EXPECT_EQ(safety.apply({NAN, 0, 0}), Eigen::Vector3d::Zero());
  EXPECT_EQ(safety.apply({0, std::numeric_limits<double>::infinity(), 0}), Eigen::Vector3d::Zero());
  EXPECT_EQ(safety.non_finite_count(), 2u);
}

TEST(ForceSafety, ClampKeepsTheDirection) {
  ForceSafety safety({7.9, 1000.0, 1e-3});
  const Eigen::Vector3d f = safety.apply({30, 40, 0});
  EXPECT_NEAR(f.norm(), 7.9, 1e-12);
  EXPECT_NEAR(f.x() / f.y(), 0.75, 1e-12);
  EXPECT_EQ(safety.clamp_count(), 1u);
}

TEST(ForceSafety, RateLimitRampsAStepAndNeverExceedsTheClamp) {
  ForceSafety safety({7.9, 1.0, 1e-3});  // 1 N per 1 ms tick
  EXPECT_NEAR(safety.max_step(), 1.0, 1e-12);
  Eigen::Vector3d previous = Eigen::Vector3d::Zero();
  for (int k = 1; k <= 12; ++k) {
    const Eigen::Vector3d f = safety.apply({0, 0, 100});
    EXPECT_LE((f - previous).norm(), 1.0 + 1e-12);
    EXPECT_LE(f.norm(), 7.9 + 1e-12);
    EXPECT_NEAR(f.z(), std::min(1.0 * k, 7.9), 1e-12) << k;
    previous = f;
  }
  // Reversal: also limited (the change vector, not each axis).
  const Eigen::Vector3d back = safety.apply({0, 0, -7.9});
  EXPECT_NEAR(back.z(), 6.9, 1e-12);
  EXPECT_GT(safety.rate_limit_count(), 0u);
}

TEST(ForceSafety, SmallChangesPassUntouched) {
  ForceSafety safety({7.9, 1.0, 1e-3});
  EXPECT_EQ(safety.apply({0.3, -0.2, 0.1}), Eigen::Vector3d(0.3, -0.2, 0.1));
  EXPECT_THROW(ForceSafety({0, 1, 1e-3}), std::invalid_argument);
}

}  // namespace
