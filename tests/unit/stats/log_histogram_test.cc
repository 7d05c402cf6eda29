// LogHistogram against the exact nearest-rank percentile of the same samples.

#include "common/stats/log_histogram.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "common/stats/percentile.h"

namespace hvss::stats {
namespace {

TEST(LogHistogram, QuantilesWithinTheResolutionOfTheExactPercentiles) {
  // Step times are skewed: a lognormal around 700 µs with a long tail, plus rare stalls.
  std::mt19937_64 rng(7);
  std::lognormal_distribution<double> step(std::log(700.0), 0.6);
  std::vector<double> samples;
  LogHistogram h;
  for (int i = 0; i < 200'000; ++i) {
    const double v = i % 5000 == 0 ? 40'000.0 + i : step(rng);
    samples.push_back(v);
    h.add(v);
  }
  ASSERT_EQ(h.count(), samples.size());
  for (double q : {0.0, 0.01, 0.1, 0.5, 0.9, 0.99, 0.999, 1.0}) {
    const double exact = percentile(samples, q);
    EXPECT_NEAR(h.quantile(q), exact, 0.01 * exact) << "q = " << q;
  }
  EXPECT_EQ(h.quantile(0), percentile(samples, 0));
  EXPECT_EQ(h.quantile(1), percentile(samples, 1));
}

TEST(LogHistogram, EqualSamplesAreExact) {
  LogHistogram h;
  for (int i = 0; i < 10; ++i) h.add(1234.5);
  EXPECT_EQ(h.quantile(0.5), 1234.5);
  EXPECT_EQ(h.quantile(0.99), 1234.5);
}

TEST(LogHistogram, OutOfRangeAndNonFiniteValues) {
  LogHistogram h(1.0, 100.0, 0.01);
  EXPECT_EQ(h.quantile(0.5), 0);  // empty
  h.add(-3);                      // underflow (a zero or negative timing)
  h.add(0.5);
  h.add(1e6);  // overflow
  h.add(std::numeric_limits<double>::quiet_NaN());
  h.add(std::numeric_limits<double>::infinity());
  EXPECT_EQ(h.count(), 3u);
  EXPECT_EQ(h.min(), -3);
  EXPECT_EQ(h.max(), 1e6);
  EXPECT_EQ(h.quantile(0), -3);
  EXPECT_EQ(h.quantile(1), 1e6);
  EXPECT_THROW(LogHistogram(0, 1, 0.01), std::invalid_argument);
  EXPECT_THROW(LogHistogram(1, 1, 0.01), std::invalid_argument);
  EXPECT_THROW(LogHistogram(1, 2, 0), std::invalid_argument);
}

}  // namespace
}  // namespace hvss::stats
