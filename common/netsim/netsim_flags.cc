#include "common/netsim/netsim_flags.h"

#include <cmath>
#include <stdexcept>

namespace hvss::netsim {
namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("latency injection: " + what);
}

}  // namespace

void add_netsim_flags(CLI::App& app, NetsimFlags& f, std::vector<std::string> directions) {
  auto* g = app.add_option_group("Latency injection",
                                 "In-process delay line on every hvss topic (docs/LATENCY.md)");
  g->add_option("--net-delay", f.delay_ms, "Fixed one-way delay, ms")
      ->check(CLI::Range(0.0, 3.6e6))
      ->each([&f](const std::string&) { f.given = true; });
  g->add_option("--net-jitter", f.jitter_ms, "Jitter standard deviation, ms")
      ->check(CLI::Range(0.0, 3.6e6))
      ->each([&f](const std::string&) { f.given = true; });
  g->add_option("--net-jitter-dist", f.jitter_dist, "Jitter distribution")
      ->check(CLI::IsMember({"uniform", "normal", "lognormal"}))
      ->capture_default_str();
  g->add_option("--net-jitter-mean", f.jitter_mean_ms, "Lognormal jitter: its mean, ms")
      ->check(CLI::Range(0.0, 3.6e6));
  g->add_option("--net-loss", f.loss, "Stationary loss rate in [0, 1)")
      ->check(CLI::Range(0.0, 1.0))
      ->each([&f](const std::string&) { f.given = true; });
  g->add_option("--net-loss-burst", f.loss_burst,
                "Mean loss burst, messages: 1 = Bernoulli, > 1 = Gilbert-Elliott")
      ->check(CLI::Range(1.0, 1e6))
      ->capture_default_str();
  g->add_flag("--net-reorder", f.reorder, "Let jitter reorder messages (default FIFO)")
      ->each([&f](const std::string&) { f.given = true; });
  g->add_option("--net-trace", f.trace_file, "Replay a per-message delay trace (CSV, delay_ms)")
      ->each([&f](const std::string&) { f.given = true; });
  g->add_option("--net-seed", f.seed, "Seed of the jitter and loss draws")->capture_default_str();
  const std::string first = directions.empty() ? std::string("both") : directions.front();
  f.direction = first;
  g->add_option("--net-direction", f.direction, "Which way the delay line applies")
      ->check(CLI::IsMember(directions))
      ->capture_default_str();
}

std::optional<DelayLineConfig> to_delay_line(const NetsimFlags& f) {
  if (!f.given) return std::nullopt;
  DelayLineConfig c;
  c.seed = f.seed;
  c.order = f.reorder ? Order::allow_reorder : Order::fifo;
  if (!f.trace_file.empty()) {
    require(f.delay_ms == 0 && f.jitter_ms == 0 && f.loss == 0,
            "--net-trace replaces --net-delay, --net-jitter and --net-loss: give it alone");
    c.trace = load_delay_trace(f.trace_file);
  } else {
    c.delay_s = f.delay_ms * 1e-3;
    if (f.jitter_ms > 0) {
      c.jitter.stddev_s = f.jitter_ms * 1e-3;
      if (f.jitter_dist == "uniform") {
        require(std::sqrt(3.0) * f.jitter_ms <= f.delay_ms + 1e-9,
                "--net-jitter " + std::to_string(f.jitter_ms) +
                    " ms uniform needs --net-delay >= sqrt(3) x the jitter (" +
                    std::to_string(std::sqrt(3.0) * f.jitter_ms) +
                    " ms): a uniform jitter wider than the delay would need negative delays");
        c.jitter.distribution = Jitter::uniform;
      } else if (f.jitter_dist == "normal") {
        c.jitter.distribution = Jitter::normal;
      } else {
        require(f.jitter_mean_ms > 0, "--net-jitter-dist lognormal needs --net-jitter-mean > 0");
        c.jitter.distribution = Jitter::lognormal;
        c.jitter.mean_s = f.jitter_mean_ms * 1e-3;
      }
    } else {
      require(f.jitter_mean_ms == 0, "--net-jitter-mean needs --net-jitter");
    }
    require(f.loss >= 0 && f.loss < 1, "--net-loss must be in [0, 1)");
    if (f.loss > 0 && f.loss_burst <= 1) {
      c.loss.model = Loss::bernoulli;
      c.loss.probability = f.loss;
    } else if (f.loss > 0) {
      // Gilbert's model with the given mean burst and stationary loss rate p / (p + r).
      c.loss.model = Loss::gilbert_elliott;
      c.loss.p_bad_to_good = 1.0 / f.loss_burst;
      c.loss.p_good_to_bad = f.loss * c.loss.p_bad_to_good / (1.0 - f.loss);
      require(c.loss.p_good_to_bad <= 1,
              "--net-loss with --net-loss-burst: loss rate too high for that burst length");
      c.loss.loss_in_good = 0;
      c.loss.loss_in_bad = 1;
    }
  }
  // Room for everything in flight at 2 kHz (a 1 kHz command stream with margin) for the longest
  // delay the configuration can produce.
  const double longest_s = c.trace ? 0.0 : c.delay_s + 6 * c.jitter.stddev_s + c.jitter.mean_s;
  c.capacity =
      std::max<std::size_t>(1024, static_cast<std::size_t>(std::ceil(longest_s * 2000)) + 64);
  c.max_message_bytes = 1;  // the transport keeps payloads itself (delayed_delivery.h)
  try {
    validate(c);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("latency injection flags: ") + e.what());
  }
  return c;
}

LinkImpairment to_impairment(const NetsimFlags& flags) {
  LinkImpairment out;
  const auto line = to_delay_line(flags);
  if (!line) return out;
  require(flags.direction == "in" || flags.direction == "out" || flags.direction == "both",
          "--net-direction must be in, out or both here");
  if (flags.direction != "out") out.inbound = line;
  if (flags.direction != "in") out.outbound = line;
  return out;
}

}  // namespace hvss::netsim
