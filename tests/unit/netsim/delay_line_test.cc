// The delay line (common/netsim/delay_line.h) on a virtual clock: exact delays, jitter statistics
// against each distribution's analytic mean and variance, loss rates and Gilbert–Elliott bursts
// against the Markov chain's analytic values, FIFO vs reordering, trace replay, bad config.
#include "common/netsim/delay_line.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace {

using namespace hvss::netsim;

constexpr std::int64_t kMs = 1'000'000;

std::array<std::byte, 8> bytes_of(std::uint64_t v) {
  std::array<std::byte, 8> b;
  std::memcpy(b.data(), &v, 8);
  return b;
}
std::uint64_t value_of(std::span<const std::byte> b) {
  std::uint64_t v = 0;
  std::memcpy(&v, b.data(), 8);
  return v;
}

DelayLineConfig small(std::size_t capacity = 1 << 17) {
  DelayLineConfig c;
  c.capacity = capacity;
  c.max_message_bytes = 8;
  return c;
}

// A delivery with its payload copied out (Delivery::bytes is only valid until the next push).
struct Got {
  std::uint64_t seq = 0;
  std::int64_t send_ns = 0, deliver_ns = 0;
  std::uint64_t value = 0;
};
Got got(const Delivery& d) { return {d.seq, d.send_ns, d.deliver_ns, value_of(d.bytes)}; }

// Pushes n messages (payload k) at `interval` and pops everything; deliveries in pop order.
struct Run {
  std::vector<Got> out;
  std::vector<PushResult> results;
};
Run run(DelayLine& line, int n, std::int64_t interval = kMs) {
  Run r;
  r.out.reserve(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const std::int64_t now = k * interval;
    while (auto d = line.pop_ready(now)) r.out.push_back(got(*d));
    r.results.push_back(line.push(now, bytes_of(static_cast<std::uint64_t>(k))));
  }
  while (auto t = line.next_delivery_ns())
    while (auto d = line.pop_ready(*t)) r.out.push_back(got(*d));
  return r;
}

struct Moments {
  double mean = 0, variance = 0;
};
Moments moments(const std::vector<double>& x) {
  Moments m;
  for (double v : x) m.mean += v;
  m.mean /= static_cast<double>(x.size());
  for (double v : x) m.variance += (v - m.mean) * (v - m.mean);
  m.variance /= static_cast<double>(x.size() - 1);
  return m;
}

std::vector<double> delays_s(const Run& r) {
  std::vector<double> d;
  for (const auto& x : r.out) d.push_back(static_cast<double>(x.deliver_ns - x.send_ns) * 1e-9);
  return d;
}

TEST(DelayLine, FixedDelayIsExactAndBytesArriveIntact) {
  auto c = small(16);
  c.delay_s = 0.010;
  DelayLine line(c);
  ASSERT_EQ(line.push(3 * kMs, bytes_of(0xDEADBEEF)), PushResult::queued);
  ASSERT_EQ(line.push(4 * kMs, bytes_of(42)), PushResult::queued);
  EXPECT_EQ(line.next_delivery_ns(), 13 * kMs);
  EXPECT_FALSE(line.pop_ready(13 * kMs - 1));
  auto d = line.pop_ready(13 * kMs);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->seq, 1u);
  EXPECT_EQ(d->send_ns, 3 * kMs);
  EXPECT_EQ(d->deliver_ns, 13 * kMs);
  EXPECT_EQ(value_of(d->bytes), 0xDEADBEEFu);
  EXPECT_FALSE(line.pop_ready(13 * kMs));
  d = line.pop_ready(100 * kMs);  // late pop: deliver_ns is still when it became ready
  ASSERT_TRUE(d);
  EXPECT_EQ(d->deliver_ns, 14 * kMs);
  EXPECT_EQ(value_of(d->bytes), 42u);
  EXPECT_EQ(line.in_flight(), 0u);
  EXPECT_EQ(line.stats().delivered, 2u);
}

TEST(DelayLine, ZeroDelayIsReadyAtOnceAndEmptyMessagesAreAllowed) {
  DelayLine line(small(4));
  ASSERT_EQ(line.push(5, {}), PushResult::queued);
  const auto d = line.pop_ready(5);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->bytes.size(), 0u);
  EXPECT_EQ(d->deliver_ns, 5);
}

TEST(DelayLine, TimeGoingBackwardsCountsAsTheLatestTimeSeen) {
  auto c = small(4);
  c.delay_s = 0.001;
  DelayLine line(c);
  line.push(10 * kMs, bytes_of(1));
  line.push(5 * kMs, bytes_of(2));  // earlier than the first push: sent "at" 10 ms
  ASSERT_TRUE(line.pop_ready(11 * kMs));
  const auto d = line.pop_ready(11 * kMs);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->send_ns, 10 * kMs);
}

TEST(DelayLine, CapacityAndSizeAreBoundsNotHints) {
  auto c = small(2);
  c.delay_s = 0.001;
  DelayLine line(c);
  EXPECT_EQ(line.push(0, bytes_of(1)), PushResult::queued);
  EXPECT_EQ(line.push(0, bytes_of(2)), PushResult::queued);
  EXPECT_EQ(line.push(0, bytes_of(3)), PushResult::full);
  const std::array<std::byte, 9> big{};
  EXPECT_EQ(line.push(0, big), PushResult::too_large);
  EXPECT_EQ(line.stats().refused, 2u);
  ASSERT_TRUE(line.pop_ready(kMs));
  EXPECT_EQ(line.push(kMs, bytes_of(4)), PushResult::queued);  // a freed slot is reused
  EXPECT_EQ(line.in_flight(), 2u);
}

TEST(DelayLine, TypedLineCarriesAValue) {
  struct Sample {
    double x;
    std::int32_t k;
  };
  DelayLineConfig c;
  c.delay_s = 0.002;
  c.capacity = 4;
  TypedDelayLine<Sample> line(c);
  EXPECT_EQ(line.line().config().max_message_bytes, sizeof(Sample));
  line.push(0, Sample{1.5, 7});
  EXPECT_FALSE(line.pop_ready(kMs));
  const auto v = line.pop_ready(2 * kMs);
  ASSERT_TRUE(v);
  EXPECT_EQ(v->x, 1.5);
  EXPECT_EQ(v->k, 7);
}

// ---- Jitter: sample moments against the analytic ones (N = 100 000, 5 standard errors) ----

constexpr int kN = 100'000;

void expect_moments(const std::vector<double>& d, double mean, double sd, double kurtosis) {
  const Moments m = moments(d);
  const double n = static_cast<double>(d.size());
  EXPECT_NEAR(m.mean, mean, 5 * sd / std::sqrt(n));
  // Standard error of the sample variance: sigma^2 sqrt((kurtosis - 1) / n).
  EXPECT_NEAR(m.variance, sd * sd, 5 * sd * sd * std::sqrt((kurtosis - 1) / n));
}

TEST(DelayLineJitter, UniformHasTheMeanVarianceAndRangeOfUOfMinusAToA) {
  auto c = small();
  c.delay_s = 0.020;
  c.order = Order::allow_reorder;  // FIFO would lengthen delays (see FifoIsTheRunningMax...)
  c.jitter = {Jitter::uniform, 0.004, 0};
  DelayLine line(c);
  const auto d = delays_s(run(line, kN));
  ASSERT_EQ(d.size(), static_cast<std::size_t>(kN));
  expect_moments(d, 0.020, 0.004, 1.8);  // uniform kurtosis 9/5
  const double a = std::sqrt(3.0) * 0.004;
  const auto [lo, hi] = std::minmax_element(d.begin(), d.end());
  EXPECT_GE(*lo, 0.020 - a - 1e-9);
  EXPECT_LE(*hi, 0.020 + a + 1e-9);
  EXPECT_LT(*lo, 0.020 - 0.99 * a);  // the whole range is used
  EXPECT_GT(*hi, 0.020 + 0.99 * a);
}

TEST(DelayLineJitter, NormalHasTheMeanVarianceAndOneSigmaMassOfAGaussian) {
  auto c = small();
  c.delay_s = 0.050;
  c.order = Order::allow_reorder;
  c.jitter = {Jitter::normal, 0.005, 0};
  DelayLine line(c);
  const auto d = delays_s(run(line, kN));
  expect_moments(d, 0.050, 0.005, 3.0);
  const auto within =
      std::count_if(d.begin(), d.end(), [](double x) { return std::abs(x - 0.050) <= 0.005; });
  const double p = std::erf(1 / std::sqrt(2.0));  // 0.6827
  EXPECT_NEAR(static_cast<double>(within) / kN, p, 5 * std::sqrt(p * (1 - p) / kN));
  EXPECT_EQ(line.stats().clamped, 0u);  // 10 sigma from zero
}

TEST(DelayLineJitter, LognormalHasTheRequestedMeanAndStddevAndIsPositive) {
  auto c = small();
  c.delay_s = 0.010;
  c.order = Order::allow_reorder;
  c.jitter = {Jitter::lognormal, 0.002, 0.005};  // sigma 2 ms, mean 5 ms
  DelayLine line(c);
  const auto d = delays_s(run(line, kN));
  // Kurtosis of a lognormal with s^2 = ln(1 + cv^2): e^{4s^2} + 2e^{3s^2} + 3e^{2s^2} - 3.
  const double s2 = std::log1p(0.4 * 0.4);
  const double kurt = std::exp(4 * s2) + 2 * std::exp(3 * s2) + 3 * std::exp(2 * s2) - 3;
  expect_moments(d, 0.015, 0.002, kurt);
  EXPECT_GT(*std::min_element(d.begin(), d.end()), 0.010);
  // Median e^mu = m / sqrt(1 + cv^2) (below the mean: the tail is on the late side).
  std::vector<double> sorted = d;
  std::nth_element(sorted.begin(), sorted.begin() + kN / 2, sorted.end());
  EXPECT_NEAR(sorted[kN / 2] - 0.010, 0.005 / std::sqrt(1 + 0.16), 0.05e-3);
}

TEST(DelayLineJitter, NormalJitterNeverDeliversBeforeTheSend) {
  auto c = small();
  c.delay_s = 0.001;
  c.order = Order::allow_reorder;
  c.jitter = {Jitter::normal, 0.002, 0};  // P(delay < 0) = Phi(-0.5) = 0.31
  DelayLine line(c);
  const auto d = delays_s(run(line, 20'000));
  EXPECT_GE(*std::min_element(d.begin(), d.end()), 0.0);
  const double p = 0.5 * std::erfc(0.5 / std::sqrt(2.0));
  EXPECT_NEAR(static_cast<double>(line.stats().clamped) / 20'000, p,
              5 * std::sqrt(p * (1 - p) / 20'000));
}

TEST(DelayLineJitter, SameSeedSameRunAndAnotherSeedAnotherRun) {
  auto c = small();
  c.delay_s = 0.020;
  c.jitter = {Jitter::normal, 0.003, 0};
  c.loss = {Loss::bernoulli, 0.1};
  c.order = Order::allow_reorder;
  auto deliveries = [&](std::uint64_t seed) {
    auto cs = c;
    cs.seed = seed;
    DelayLine line(cs);
    std::vector<std::pair<std::uint64_t, std::int64_t>> v;
    for (const auto& d : run(line, 5000).out) v.emplace_back(d.value, d.deliver_ns);
    return v;
  };
  const auto a = deliveries(7), b = deliveries(7), other = deliveries(8);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, other);
}

TEST(DelayLineJitter, SwitchingJitterOnDoesNotChangeWhichMessagesAreLost) {
  auto c = small();
  c.delay_s = 0.020;
  c.loss = {Loss::bernoulli, 0.2};
  DelayLine plain(c);
  c.jitter = {Jitter::uniform, 0.005, 0};
  DelayLine jittered(c);
  const auto a = run(plain, 5000).results, b = run(jittered, 5000).results;
  EXPECT_EQ(a, b);
}

// ---- Loss ----

TEST(DelayLineLoss, BernoulliLossRateIsP) {
  auto c = small();
  c.loss = {Loss::bernoulli, 0.1};
  DelayLine line(c);
  const auto r = run(line, kN);
  const double rate = static_cast<double>(line.stats().lost) / kN;
  EXPECT_NEAR(rate, 0.1, 5 * std::sqrt(0.1 * 0.9 / kN));
  EXPECT_EQ(line.stats().delivered + line.stats().lost, static_cast<std::uint64_t>(kN));
  EXPECT_EQ(r.out.size(), line.stats().delivered);
}

TEST(DelayLineLoss, ProbabilityZeroAndOneAreExact) {
  for (const double p : {0.0, 1.0}) {
    auto c = small();
    c.loss = {Loss::bernoulli, p};
    DelayLine line(c);
    run(line, 1000);
    EXPECT_EQ(line.stats().lost, static_cast<std::uint64_t>(1000 * p)) << p;
  }
}

// Lengths of the runs of consecutive lost messages.
std::vector<double> loss_bursts(const std::vector<PushResult>& results) {
  std::vector<double> bursts;
  int run_length = 0;
  for (const auto r : results) {
    if (r == PushResult::lost) {
      ++run_length;
    } else if (run_length > 0) {
      bursts.push_back(run_length);
      run_length = 0;
    }
  }
  return bursts;
}

TEST(DelayLineLoss, GilbertBurstsAreGeometricWithMeanOneOverR) {
  constexpr int n = 400'000;
  constexpr double p = 0.02, r = 0.25;
  auto c = small();
  c.loss.model = Loss::gilbert_elliott;
  c.loss.p_good_to_bad = p;
  c.loss.p_bad_to_good = r;  // loss_in_good 0, loss_in_bad 1: Gilbert's model
  DelayLine line(c);
  const auto results = run(line, n).results;
  // Loss rate = stationary P(bad) = p / (p + r). Successive messages are correlated (the chain's
  // second eigenvalue is 1 - p - r), which inflates the variance of the mean by (1+l)/(1-l).
  const double pi_bad = p / (p + r), lambda = 1 - p - r;
  const double se = std::sqrt(pi_bad * (1 - pi_bad) / n * (1 + lambda) / (1 - lambda));
  EXPECT_NEAR(static_cast<double>(line.stats().lost) / n, pi_bad, 5 * se);
  // Burst length ~ Geometric(r): mean 1/r, variance (1-r)/r^2, P(1) = r, P(2) = r(1-r).
  const auto bursts = loss_bursts(results);
  ASSERT_GT(bursts.size(), 5000u);
  const double nb = static_cast<double>(bursts.size());
  const Moments m = moments(bursts);
  EXPECT_NEAR(m.mean, 1 / r, 5 * std::sqrt((1 - r) / (r * r) / nb));
  EXPECT_NEAR(m.variance, (1 - r) / (r * r), 0.1 * (1 - r) / (r * r));
  const double ones = static_cast<double>(std::count(bursts.begin(), bursts.end(), 1.0)) / nb;
  const double twos = static_cast<double>(std::count(bursts.begin(), bursts.end(), 2.0)) / nb;
  EXPECT_NEAR(ones, r, 5 * std::sqrt(r * (1 - r) / nb));
  EXPECT_NEAR(twos, r * (1 - r), 5 * std::sqrt(r * (1 - r) * (1 - r * (1 - r)) / nb));
  // The gaps between bursts are Geometric(p) (mean 1/p): bursty, not the iid rate's 1/(1-rate).
  int gaps = 0, gap_total = 0, gap = 0;
  for (const auto res : results) {
    if (res == PushResult::lost) {
      if (gap > 0) ++gaps, gap_total += gap;
      gap = 0;
    } else {
      ++gap;
    }
  }
  EXPECT_NEAR(static_cast<double>(gap_total) / gaps, 1 / p,
              5 * std::sqrt((1 - p) / (p * p) / gaps));
}

TEST(DelayLineLoss, GilbertElliottLossRateMixesBothStates) {
  constexpr int n = 400'000;
  auto c = small();
  c.loss.model = Loss::gilbert_elliott;
  c.loss.p_good_to_bad = 0.05;
  c.loss.p_bad_to_good = 0.2;
  c.loss.loss_in_good = 0.01;
  c.loss.loss_in_bad = 0.5;
  DelayLine line(c);
  run(line, n);
  const double pi_bad = 0.05 / 0.25;
  const double rate = (1 - pi_bad) * 0.01 + pi_bad * 0.5;  // 0.108
  // Loose bound from the burst-inflated variance (l = 0.75 -> factor 7) plus the within-state
  // Bernoulli draws: 5 standard errors.
  const double se = std::sqrt(rate * (1 - rate) / n * 7);
  EXPECT_NEAR(static_cast<double>(line.stats().lost) / n, rate, 5 * se);
}

// ---- Ordering ----

TEST(DelayLineOrder, JitterReordersWhenAllowedAndFifoIsTheRunningMaxOfTheSameDraws) {
  auto c = small();
  c.delay_s = 0.020;
  c.jitter = {Jitter::normal, 0.005, 0};  // 5 ms jitter on 1 ms sends: plenty of overtaking
  c.order = Order::allow_reorder;
  DelayLine reorder(c);
  c.order = Order::fifo;
  DelayLine fifo(c);
  const auto r = run(reorder, 5000), f = run(fifo, 5000);
  ASSERT_EQ(r.out.size(), 5000u);
  ASSERT_EQ(f.out.size(), 5000u);

  EXPECT_GT(reorder.stats().reordered, 1000u);
  for (std::size_t i = 1; i < r.out.size(); ++i)  // popped in delivery-time order
    EXPECT_LE(r.out[i - 1].deliver_ns, r.out[i].deliver_ns);

  EXPECT_EQ(fifo.stats().reordered, 0u);
  // Same seed, same draws: FIFO delivery of message k = max over j <= k of its own time.
  std::vector<std::int64_t> own(5000);
  for (const auto& d : r.out) own[d.value] = d.deliver_ns;
  std::int64_t running = 0;
  for (std::size_t k = 0; k < f.out.size(); ++k) {
    ASSERT_EQ(f.out[k].value, k);
    running = std::max(running, own[k]);
    ASSERT_EQ(f.out[k].deliver_ns, running) << k;
  }
}

TEST(DelayLineOrder, TiesAreDeliveredInPushOrder) {
  auto c = small(8);
  c.order = Order::allow_reorder;
  c.delay_s = 0.005;
  DelayLine line(c);
  for (std::uint64_t k = 0; k < 5; ++k) line.push(0, bytes_of(k));
  for (std::uint64_t k = 0; k < 5; ++k) EXPECT_EQ(value_of(line.pop_ready(5 * kMs)->bytes), k);
}

// ---- Trace replay ----

TEST(DelayLineTrace, ReplaysEachMessagesDelayAndLossThenStartsOver) {
  auto c = small(16);
  c.order = Order::allow_reorder;
  c.trace = DelayTrace{{1 * kMs, 5 * kMs, DelayTrace::kLost, 0, 2 * kMs}};
  DelayLine line(c);
  const auto r = run(line, 7, 10 * kMs);  // sends at 0, 10, ..., 60 ms
  const std::vector<PushResult> expect_results = {
      PushResult::queued, PushResult::queued, PushResult::lost,  PushResult::queued,
      PushResult::queued, PushResult::queued, PushResult::queued};
  EXPECT_EQ(r.results, expect_results);
  const std::vector<std::pair<std::uint64_t, std::int64_t>> expect = {
      {0, 1 * kMs}, {1, 15 * kMs}, {3, 30 * kMs}, {4, 42 * kMs}, {5, 51 * kMs}, {6, 65 * kMs}};
  ASSERT_EQ(r.out.size(), expect.size());
  for (std::size_t i = 0; i < expect.size(); ++i) {
    EXPECT_EQ(r.out[i].value, expect[i].first);
    EXPECT_EQ(r.out[i].deliver_ns, expect[i].second);
  }
}

TEST(DelayLineTrace, FifoHoldsALateTraceMessagesSuccessors) {
  auto c = small(16);
  c.trace = DelayTrace{{30 * kMs, 1 * kMs}};
  DelayLine line(c);
  const auto r = run(line, 2, 10 * kMs);
  ASSERT_EQ(r.out.size(), 2u);
  EXPECT_EQ(r.out[0].deliver_ns, 30 * kMs);
  EXPECT_EQ(r.out[1].deliver_ns, 30 * kMs);  // would be 11 ms: waits behind the first
  EXPECT_EQ(r.out[1].value, 1u);
}

// ---- Bad configurations ----

TEST(DelayLineConfig, BadValuesAreRejectedNamingTheField) {
  auto expect_bad = [](DelayLineConfig c, const char* field) {
    try {
      DelayLine line(std::move(c));
      ADD_FAILURE() << "accepted: " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  DelayLineConfig c;
  c.delay_s = -0.001;
  expect_bad(c, "delay_s");
  c = {};
  c.delay_s = NAN;
  expect_bad(c, "delay_s");
  c = {};
  c.capacity = 0;
  expect_bad(c, "capacity");
  c = {};
  c.max_message_bytes = 0;
  expect_bad(c, "max_message_bytes");
  c = {};
  c.jitter = {Jitter::none, 0.001, 0};
  expect_bad(c, "jitter");
  c = {};
  c.delay_s = 0.001;
  c.jitter = {Jitter::uniform, 0.001, 0};  // half-width 1.73 ms > 1 ms
  expect_bad(c, "uniform");
  c = {};
  c.jitter = {Jitter::normal, -1, 0};
  expect_bad(c, "stddev_s");
  c = {};
  c.jitter = {Jitter::lognormal, 0.001, 0};
  expect_bad(c, "mean_s");
  c = {};
  c.loss = {Loss::bernoulli, 1.5};
  expect_bad(c, "loss.probability");
  c = {};
  c.loss = {Loss::none, 0.1};
  expect_bad(c, "loss.probability");
  c = {};
  c.loss.model = Loss::gilbert_elliott;
  c.loss.p_good_to_bad = 0.1;
  c.loss.p_bad_to_good = 0;
  expect_bad(c, "p_bad_to_good");
  c = {};
  c.loss.model = Loss::gilbert_elliott;
  c.loss.loss_in_bad = -0.1;
  expect_bad(c, "loss_in_bad");
  c = {};
  c.trace = DelayTrace{};
  expect_bad(c, "trace");
  c = {};
  c.trace = DelayTrace{{kMs}};
  c.delay_s = 0.001;
  expect_bad(c, "trace");
  c = {};
  c.trace = DelayTrace{{-5}};
  expect_bad(c, "trace");
  // and a good one passes
  c = {};
  c.delay_s = 0.01;
  c.jitter = {Jitter::uniform, 0.005, 0};
  EXPECT_NO_THROW(validate(c));
}

}  // namespace
