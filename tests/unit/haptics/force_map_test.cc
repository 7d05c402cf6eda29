// Map step: Eq. 1 as printed (analytical values and its defects) and the corrected ForceMap.
#include "common/haptics/force_map.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <Eigen/Geometry>

namespace hvss::haptics {
namespace {

using Eigen::Vector3d;
constexpr double kPi = std::numbers::pi;
constexpr double kT = 2.0;  // paper: mapped to 0~2 N
constexpr double kC = 1.0;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---------------------------------------------------------------- Eq. 1 as printed

TEST(PrintedForceMap, AnalyticalValuesWhereAtanIsExact) {
  // forceMax - pi = 4c * tan(theta)  =>  largest component -> 2*theta*T/pi.
  const PrintedForceMap map(kT, kC);
  struct Point {
    double tan_theta;
    double theta;
  };
  for (const Point p : {Point{1.0 / std::sqrt(3.0), kPi / 6}, Point{1.0, kPi / 4},
                        Point{std::sqrt(3.0), kPi / 3}}) {
    const double m = kPi + 4.0 * kC * p.tan_theta;
    const Vector3d f(m, -0.5 * m, 0.25 * m);  // x is the largest component
    const Vector3d out = map.apply(f);
    const double largest = 2.0 * p.theta * kT / kPi;  // T/3, T/2, 2T/3
    EXPECT_NEAR(out.x(), largest, 1e-12);
    EXPECT_NEAR(out.y(), -0.5 * largest, 1e-12);  // same factor on every axis
    EXPECT_NEAR(out.z(), 0.25 * largest, 1e-12);
  }
  // A general point, computed by hand: f = (10, 0, -4), c = 1, T = 2.
  const Vector3d out = map.apply(Vector3d(10.0, 0.0, -4.0));
  const double factor = 2.0 * std::atan((10.0 - kPi) / 4.0) * 2.0 / (kPi * 10.0);
  EXPECT_NEAR(out.x(), 10.0 * factor, 1e-14);
  EXPECT_EQ(out.y(), 0.0);
  EXPECT_NEAR(out.z(), -4.0 * factor, 1e-14);
}

TEST(PrintedForceMap, ReversesTheForceBelowPi) {
  // Defect: forceMax < pi makes atan's argument negative; the device pushes the other way.
  const PrintedForceMap map(kT, kC);
  for (const double m : {0.01, 0.5, 1.0, 2.0, 3.0}) {
    const Vector3d f = Vector3d(1.0, 0.5, -0.25) * m;
    const Vector3d out = map.apply(f);
    EXPECT_LT(out.dot(f), 0.0) << "forceMax = " << m;
  }
  EXPECT_GT(map.apply(Vector3d(4.0, 0.0, 0.0)).x(), 0.0);           // above pi the sign is right
  EXPECT_NEAR(map.apply(Vector3d(kPi, 0.0, 0.0)).x(), 0.0, 1e-15);  // a pi-sized force is lost
}

TEST(PrintedForceMap, ZeroForceGivesNaN) {
  // Defect: forceMax = 0 -> 0/0.
  const PrintedForceMap map(kT, kC);
  const Vector3d out = map.apply(Vector3d::Zero());
  EXPECT_TRUE(std::isnan(out.x()) && std::isnan(out.y()) && std::isnan(out.z()));
}

TEST(PrintedForceMap, IsNotMonotoneAndJumpsAtZero) {
  const PrintedForceMap map(kT, kC);
  const auto size = [&](double m) { return map.apply(Vector3d(m, 0.0, 0.0)).norm(); };
  // |out| falls from near-zero forces down to 0 at pi, then rises again.
  EXPECT_GT(size(0.1), size(1.0));
  EXPECT_GT(size(1.0), size(3.0));
  EXPECT_LT(size(3.0), size(10.0));
  // The limit at 0+ is (2T/pi) atan(pi/(4c)), not 0: a discontinuity at the origin.
  const double limit = 2.0 * kT / kPi * std::atan(kPi / (4.0 * kC));
  EXPECT_NEAR(size(1e-9), limit, 1e-8);
  EXPECT_GT(limit, 0.8);
}

TEST(PrintedForceMap, BoundHoldsPerComponentNotForTheVector) {
  // forceMax is the infinity norm: a diagonal force maps to about sqrt(3)*T, above the device
  // limit the map is supposed to enforce.
  const PrintedForceMap map(kT, kC);
  const Vector3d out = map.apply(Vector3d(1e6, 1e6, 1e6));
  EXPECT_NEAR(out.norm(), std::sqrt(3.0) * kT, 1e-3);
  EXPECT_GT(out.norm(), 1.7 * kT);
}

// ---------------------------------------------------------------- corrected ForceMap

ForceMap make_map(double t = kT, double c = kC, double k = 4.0) {
  return ForceMap(ForceMapConfig{.force_threshold = t, .common_force = c, .softness = k});
}

TEST(ForceMap, AnalyticalValues) {
  const ForceMap map = make_map();
  EXPECT_EQ(map.magnitude(0.0), 0.0);
  EXPECT_NEAR(map.magnitude(4.0 * kC), kT / 2, 1e-14);                         // k*c -> T/2
  EXPECT_NEAR(map.magnitude(4.0 * kC * std::sqrt(3.0)), 2.0 * kT / 3, 1e-14);  // -> 2T/3
  EXPECT_NEAR(map.magnitude(kC), 2.0 / kPi * std::atan(0.25) * kT, 1e-14);     // c -> 0.156 T
  EXPECT_NEAR(map.slope_at_zero(), 2.0 * kT / (kPi * 4.0 * kC), 1e-15);
  // Equivalent form T*(2/pi)*atan(pi|F|/(2Ts)) with s = pi*k*c/(2T) = 1/slope_at_zero.
  const double s = kPi * 4.0 * kC / (2.0 * kT);
  for (const double f : {0.3, 2.0, 17.0}) {
    EXPECT_NEAR(map.magnitude(f), kT * 2.0 / kPi * std::atan(kPi * f / (2.0 * kT * s)), 1e-14);
  }
  const Vector3d out = map.apply(Vector3d(3.0, 0.0, 4.0));  // |F| = 5
  EXPECT_NEAR(out.norm(), 2.0 * kT / kPi * std::atan(5.0 / 4.0), 1e-14);
  EXPECT_NEAR(out.x() / out.z(), 0.75, 1e-14);
}

TEST(ForceMap, ZeroAtZeroAndLinearNearIt) {
  const ForceMap map = make_map();
  EXPECT_EQ(map.apply(Vector3d::Zero()), Vector3d::Zero());
  EXPECT_EQ(map.apply(Vector3d(-0.0, 0.0, -0.0)).norm(), 0.0);
  const Vector3d tiny(1e-9, -2e-9, 3e-9);
  EXPECT_TRUE(map.apply(tiny).isApprox(map.slope_at_zero() * tiny, 1e-12));
  const Vector3d denormal(5e-320, 0.0, -5e-320);  // no division trouble at the bottom either
  const Vector3d out = map.apply(denormal);
  EXPECT_TRUE(out.allFinite());
  EXPECT_GT(out.x(), 0.0);
  EXPECT_LT(out.z(), 0.0);
}

TEST(ForceMap, AgreesWithEquationOneForLargeAxisAlignedForces) {
  // Dropping "- pi" only matters for small forces: atan(b) - atan(a) <= (b - a)/(1 + a^2).
  const PrintedForceMap printed(kT, kC);
  const ForceMap map = make_map();
  for (const double m : {10.0, 100.0, 1000.0, 1e5}) {
    const double a = (m - kPi) / (4.0 * kC);
    const double bound = (2.0 * kT / kPi) * (kPi / (4.0 * kC)) / (1.0 + a * a);
    const double diff =
        map.apply(Vector3d(0.0, -m, 0.0)).y() - printed.apply(Vector3d(0.0, -m, 0.0)).y();
    EXPECT_LE(std::abs(diff), bound + 1e-15) << m;
  }
}

TEST(ForceMap, ContinuousUnderDenseSampling) {
  // Lipschitz with constant slope_at_zero(): no jump between neighbouring samples, also along
  // lines through and next to the origin (where Eq. 1 as printed jumps and is NaN).
  const ForceMap map = make_map();
  const double lipschitz = map.slope_at_zero();
  const Vector3d directions[] = {Vector3d(1, 0, 0), Vector3d(1, 1, 1).normalized(),
                                 Vector3d(-0.3, 0.8, 0.52).normalized()};
  const Vector3d offsets[] = {Vector3d::Zero(), Vector3d(0.0, 1e-3, 0.0), Vector3d(0.4, -2, 7)};
  constexpr double kStep = 1e-3;
  for (const Vector3d& d : directions) {
    for (const Vector3d& o : offsets) {
      Vector3d previous = map.apply(o - 50.0 * d);
      double largest_jump = 0.0;
      for (int i = 1; i <= 100000; ++i) {
        const Vector3d current = map.apply(o + (-50.0 + i * kStep) * d);
        largest_jump = std::max(largest_jump, (current - previous).norm());
        previous = current;
      }
      EXPECT_LE(largest_jump, lipschitz * kStep * (1.0 + 1e-9));
    }
  }
}

TEST(ForceMap, MonotoneInTheForceSize) {
  const ForceMap map = make_map();
  const Vector3d d = Vector3d(2, -1, 0.5).normalized();
  double previous_magnitude = 0.0;
  double previous_norm = 0.0;
  for (double f = 1e-6; f < 1e7; f *= 1.01) {
    const double magnitude = map.magnitude(f);
    const double norm = map.apply(f * d).norm();
    EXPECT_GT(magnitude, previous_magnitude * (1 - 1e-15)) << f;
    EXPECT_GE(norm, previous_norm * (1 - 1e-15)) << f;
    previous_magnitude = magnitude;
    previous_norm = norm;
  }
}

TEST(ForceMap, PreservesDirection) {
  const ForceMap map = make_map();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> component(-1.0, 1.0);
  std::uniform_real_distribution<double> decade(-300.0, 300.0);
  for (int i = 0; i < 20000; ++i) {
    const Vector3d f =
        Vector3d(component(rng), component(rng), component(rng)) * std::pow(10.0, decade(rng));
    const Vector3d out = map.apply(f);
    ASSERT_TRUE(out.allFinite()) << f.transpose();
    // Compare directions after scaling by the largest component (the norms of 1e-300 vectors
    // underflow).
    const double out_largest = out.cwiseAbs().maxCoeff();
    if (out_largest == 0.0) continue;  // the output itself underflowed
    const Vector3d u = (f / f.cwiseAbs().maxCoeff()).normalized();
    const Vector3d v = (out / out_largest).normalized();
    EXPECT_LE(v.cross(u).norm(), 1e-12) << f.transpose();
    EXPECT_GT(v.dot(u), 0.0);
  }
}

TEST(ForceMap, PerAxisSaturationWouldRotateTheForce) {
  // Why the whole vector is scaled: the same curve applied to each axis on its own turns
  // (100, 10, 0) from 5.7 deg to 38 deg off the x axis.
  const ForceMap map = make_map();
  const Vector3d f(100.0, 10.0, 0.0);
  Vector3d per_axis;
  for (int a = 0; a < 3; ++a) per_axis[a] = std::copysign(map.magnitude(std::abs(f[a])), f[a]);
  const auto angle_deg = [](const Vector3d& v) { return std::atan2(v.y(), v.x()) * 180 / kPi; };
  EXPECT_NEAR(angle_deg(f), 5.71, 0.01);
  EXPECT_NEAR(angle_deg(per_axis), 37.87, 0.01);
  EXPECT_NEAR(angle_deg(map.apply(f)), angle_deg(f), 1e-12);
}

TEST(ForceMap, BoundedByThresholdForAnyInput) {
  const ForceMap map = make_map();
  const double bound = kT * (1.0 + 4 * std::numeric_limits<double>::epsilon());
  const double max = std::numeric_limits<double>::max();
  for (const Vector3d& f : {Vector3d(max, max, max), Vector3d(-max, max, 1.0),
                            Vector3d(1e300, -1e300, 1e-300), Vector3d(1e200, 0, 0)}) {
    const Vector3d out = map.apply(f);
    ASSERT_TRUE(out.allFinite());
    EXPECT_LE(out.norm(), bound);
    EXPECT_NEAR(out.norm(), kT, 1e-12);
  }
  EXPECT_NEAR(map.apply(Vector3d(max, max, max)).x(), kT / std::sqrt(3.0), 1e-12);
  // Random fuzz over every scale, signs and the special values.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> decade(-320.0, 308.0);
  std::uniform_int_distribution<int> kind(0, 9);
  for (int i = 0; i < 50000; ++i) {
    Vector3d f;
    for (int a = 0; a < 3; ++a) {
      switch (kind(rng)) {
        case 0:
          f[a] = kInf;
          break;
        case 1:
          f[a] = -kInf;
          break;
        case 2:
          f[a] = kNaN;
          break;
        case 3:
          f[a] = 0.0;
          break;
        default:
          f[a] = unit(rng) * std::pow(10.0, decade(rng));
      }
    }
    const Vector3d out = map.apply(f);
    ASSERT_TRUE(out.allFinite()) << f.transpose();
    EXPECT_LE(out.norm(), bound) << f.transpose();
    if (f.hasNaN()) {
      EXPECT_EQ(out, Vector3d::Zero());
    }
  }
}

TEST(ForceMap, NaNInGivesZeroOut) {
  const ForceMap map = make_map();
  EXPECT_EQ(map.apply(Vector3d(kNaN, 1.0, 2.0)), Vector3d::Zero());
  EXPECT_EQ(map.apply(Vector3d(1e9, 0.0, -kNaN)), Vector3d::Zero());
  EXPECT_EQ(map.apply(Vector3d(kInf, kNaN, 0.0)), Vector3d::Zero());
  EXPECT_EQ(map.magnitude(kNaN), 0.0);
}

TEST(ForceMap, InfinitySaturatesAlongTheInfiniteAxes) {
  const ForceMap map = make_map();
  EXPECT_TRUE(map.apply(Vector3d(kInf, 5.0, 0.0)).isApprox(Vector3d(kT, 0, 0)));
  EXPECT_TRUE(map.apply(Vector3d(-kInf, kInf, 1.0)).isApprox(Vector3d(-1, 1, 0).normalized() * kT));
  EXPECT_NEAR(map.magnitude(kInf), kT, 0.0);
}

TEST(ForceMap, SlopeMatchesFiniteDifferences) {
  const ForceMap map = make_map(2.0, 3.0, 4.0);
  for (const double f : {1e-3, 0.5, 3.0, 12.0, 40.0, 400.0}) {
    const double h = 1e-5 * std::max(1.0, f);
    const double fd = (map.magnitude(f + h) - map.magnitude(f - h)) / (2.0 * h);
    EXPECT_NEAR(map.slope(f), fd, 1e-7 * map.slope_at_zero()) << f;
  }
  // One-sided at zero: the slope is finite there.
  const double h = 1e-7;
  EXPECT_NEAR(map.slope(0.0), map.magnitude(h) / h, 1e-9);
  EXPECT_NEAR(map.slope(0.0), map.slope_at_zero(), 0.0);
  EXPECT_TRUE(std::isfinite(map.slope_at_zero()));
}

TEST(ForceMap, CommonForceSetsTheSoftness) {
  ForceMap map = make_map();
  EXPECT_TRUE(map.set_common_force(25.0));
  EXPECT_EQ(map.common_force(), 25.0);
  EXPECT_NEAR(map.magnitude(100.0), kT / 2, 1e-14);  // k*c = 100 N -> T/2
  EXPECT_FALSE(map.set_common_force(0.0));
  EXPECT_FALSE(map.set_common_force(-1.0));
  EXPECT_FALSE(map.set_common_force(kNaN));
  EXPECT_FALSE(map.set_common_force(kInf));
  EXPECT_EQ(map.common_force(), 25.0);  // bad estimates leave the map as it was
}

TEST(ForceMap, RejectsBadConfiguration) {
  EXPECT_THROW(make_map(0.0), std::invalid_argument);
  EXPECT_THROW(make_map(kT, -1.0), std::invalid_argument);
  EXPECT_THROW(make_map(kT, kC, kNaN), std::invalid_argument);
  EXPECT_THROW(make_map(kInf), std::invalid_argument);
  EXPECT_NO_THROW(ForceMap{});
}

}  // namespace
}  // namespace hvss::haptics
