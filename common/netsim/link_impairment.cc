#include "common/netsim/link_impairment.h"

#include <cstdio>

namespace hvss::netsim {

DelayLineConfig for_topic(const DelayLineConfig& config, std::uint32_t topic, bool reliable) {
  DelayLineConfig c = config;
  c.seed = config.seed * 0x9E3779B97F4A7C15ull + topic;  // distinct per topic, same for a seed
  if (reliable) {
    c.loss = LossConfig{};
    c.order = Order::fifo;
    if (c.trace) {
      // A trace's lost entries are delays a reliable topic never shows: replay the delays only,
      // a lost entry taking the delay before it.
      std::int64_t last = 0;
      for (auto& d : c.trace->delay_ns) d = d == DelayTrace::kLost ? last : (last = d);
    }
  }
  return c;
}

std::string describe(const DelayLineConfig& c) {
  char buf[256];
  std::string out;
  if (c.trace) {
    std::snprintf(buf, sizeof buf, "delay trace (%zu messages, repeating)",
                  c.trace->delay_ns.size());
    out = buf;
  } else {
    std::snprintf(buf, sizeof buf, "delay %g ms", c.delay_s * 1e3);
    out = buf;
    switch (c.jitter.distribution) {
      case Jitter::none:
        break;
      case Jitter::uniform:
        std::snprintf(buf, sizeof buf, ", jitter uniform sigma %g ms", c.jitter.stddev_s * 1e3);
        out += buf;
        break;
      case Jitter::normal:
        std::snprintf(buf, sizeof buf, ", jitter normal sigma %g ms", c.jitter.stddev_s * 1e3);
        out += buf;
        break;
      case Jitter::lognormal:
        std::snprintf(buf, sizeof buf, ", jitter lognormal mean %g ms sigma %g ms",
                      c.jitter.mean_s * 1e3, c.jitter.stddev_s * 1e3);
        out += buf;
        break;
    }
    const auto& l = c.loss;
    switch (l.model) {
      case Loss::none:
        break;
      case Loss::bernoulli:
        std::snprintf(buf, sizeof buf, ", loss Bernoulli %g %%", l.probability * 100);
        out += buf;
        break;
      case Loss::gilbert_elliott: {
        const double rate = l.p_good_to_bad + l.p_bad_to_good > 0
                                ? l.p_good_to_bad / (l.p_good_to_bad + l.p_bad_to_good)
                                : 0.0;
        std::snprintf(buf, sizeof buf,
                      ", loss Gilbert-Elliott p %g r %g (bad state %g %%, mean burst %g)",
                      l.p_good_to_bad, l.p_bad_to_good, rate * 100,
                      l.p_bad_to_good > 0 ? 1.0 / l.p_bad_to_good : 0.0);
        out += buf;
        break;
      }
    }
  }
  out += c.order == Order::fifo ? ", fifo" : ", reordering allowed";
  std::snprintf(buf, sizeof buf, ", seed %llu", static_cast<unsigned long long>(c.seed));
  out += buf;
  return out;
}

std::string describe(const LinkImpairment& i) {
  return "inbound: " + (i.inbound ? describe(*i.inbound) : std::string("none")) +
         "; outbound: " + (i.outbound ? describe(*i.outbound) : std::string("none"));
}

double round_trip_delay_s(const LinkImpairment& impairment) {
  double s = 0;
  for (const auto* line : {&impairment.inbound, &impairment.outbound}) {
    if (!line->has_value() || (*line)->trace) continue;
    s += (*line)->delay_s;
    if ((*line)->jitter.distribution == Jitter::lognormal) s += (*line)->jitter.mean_s;
  }
  return s;
}

}  // namespace hvss::netsim
