// common/netsim/netsim_flags.h: the shared --net-* flags become the delay line they describe, and
// combinations the line cannot honour are refused by flag name.
#include "common/netsim/netsim_flags.h"

#include <gtest/gtest.h>

#include <algorithm>

#include <stdexcept>
#include <string>
#include <vector>

namespace hvss::netsim {
namespace {

NetsimFlags parse(std::vector<std::string> args,
                  std::vector<std::string> dirs = {"both", "in", "out"}) {
  CLI::App app;
  NetsimFlags f;
  add_netsim_flags(app, f, std::move(dirs));
  std::reverse(args.begin(), args.end());  // CLI11 takes the vector back to front
  app.parse(args);
  return f;
}

std::string error_of(const NetsimFlags& f) {
  try {
    to_delay_line(f);
  } catch (const std::exception& e) {
    return e.what();
  }
  return {};
}

TEST(NetsimFlags, NoFlagNoImpairment) {
  const auto f = parse({});
  EXPECT_FALSE(to_delay_line(f).has_value());
  EXPECT_FALSE(to_impairment(f).any());
}

TEST(NetsimFlags, DelayJitterAndBurstyLoss) {
  const auto f = parse({"--net-delay", "50", "--net-jitter", "10", "--net-loss", "0.05",
                        "--net-loss-burst", "4", "--net-seed", "7", "--net-direction", "in"});
  const auto c = to_delay_line(f);
  ASSERT_TRUE(c);
  EXPECT_DOUBLE_EQ(c->delay_s, 0.05);
  EXPECT_EQ(c->jitter.distribution, Jitter::uniform);
  EXPECT_DOUBLE_EQ(c->jitter.stddev_s, 0.01);
  EXPECT_EQ(c->loss.model, Loss::gilbert_elliott);
  EXPECT_DOUBLE_EQ(c->loss.p_bad_to_good, 0.25);
  // Stationary loss rate p / (p + r) is what was asked for.
  EXPECT_NEAR(c->loss.p_good_to_bad / (c->loss.p_good_to_bad + c->loss.p_bad_to_good), 0.05, 1e-12);
  EXPECT_EQ(c->seed, 7u);
  EXPECT_EQ(c->order, Order::fifo);
  const auto i = to_impairment(f);
  EXPECT_TRUE(i.inbound.has_value());
  EXPECT_FALSE(i.outbound.has_value());
  EXPECT_NE(describe(i).find("Gilbert-Elliott"), std::string::npos) << describe(i);
}

TEST(NetsimFlags, BernoulliWithoutABurstAndReordering) {
  const auto c = to_delay_line(parse({"--net-delay", "5", "--net-loss", "0.1", "--net-reorder"}));
  ASSERT_TRUE(c);
  EXPECT_EQ(c->loss.model, Loss::bernoulli);
  EXPECT_DOUBLE_EQ(c->loss.probability, 0.1);
  EXPECT_EQ(c->order, Order::allow_reorder);
}

TEST(NetsimFlags, BadCombinationsNameTheFlag) {
  EXPECT_NE(error_of(parse({"--net-delay", "5", "--net-jitter", "10"})).find("--net-jitter"),
            std::string::npos);
  EXPECT_NE(error_of(parse({"--net-jitter", "1", "--net-jitter-dist", "lognormal"}))
                .find("--net-jitter-mean"),
            std::string::npos);
  EXPECT_NE(error_of(parse({"--net-delay", "5", "--net-trace", "x.csv"})).find("--net-trace"),
            std::string::npos);
  EXPECT_NE(error_of(parse({"--net-trace", "/nonexistent/trace.csv"})).find("trace.csv"),
            std::string::npos);
  EXPECT_THROW(parse({"--net-loss", "1.5"}), CLI::ValidationError);
  EXPECT_THROW(parse({"--net-direction", "sideways"}), CLI::ValidationError);
}

TEST(LinkImpairment, ReliableTopicsKeepDelayButNeitherLossNorReordering) {
  DelayLineConfig c;
  c.delay_s = 0.02;
  c.loss.model = Loss::bernoulli;
  c.loss.probability = 0.3;
  c.order = Order::allow_reorder;
  const auto reliable = for_topic(c, 4, true);
  EXPECT_DOUBLE_EQ(reliable.delay_s, 0.02);
  EXPECT_EQ(reliable.loss.model, Loss::none);
  EXPECT_EQ(reliable.order, Order::fifo);
  const auto best_effort = for_topic(c, 2, false);
  EXPECT_EQ(best_effort.loss.model, Loss::bernoulli);
  EXPECT_NE(best_effort.seed, for_topic(c, 1, false).seed);  // own losses per topic
}

}  // namespace
}  // namespace hvss::netsim
