#pragma once
// The one command-line flag set for latency injection (docs/LATENCY.md), shared by hvss-client,
// hvss-server and hvss-relay so every program spells it the same way:
//
//   --net-delay MS          fixed one-way delay
//   --net-jitter MS         jitter standard deviation (delay_line.h: uniform, normal, lognormal)
//   --net-jitter-dist D     uniform (default) | normal | lognormal
//   --net-jitter-mean MS    lognormal only: the jitter's mean
//   --net-loss P            stationary loss rate in [0, 1)
//   --net-loss-burst N      mean loss burst length in messages: 1 (default) = Bernoulli, > 1 =
//                           Gilbert's two-state model (lost in the bad state only; r = 1/N,
//                           p = P r / (1 - P), so P is still the loss rate)
//   --net-reorder           let jitter reorder messages (default FIFO: none overtakes another)
//   --net-trace FILE        replay a recorded per-message delay trace (delay_trace.h) instead
//   --net-seed N            seed of the jitter and loss draws (default 1)
//   --net-direction D       which way it applies: the program names its choices (client and
//                           server: in | out | both, default both; relay: a2b | b2a | both)
//
// No flag given: no impairment. Bad combinations (jitter without a delay large enough for
// uniform jitter, loss outside [0, 1), a trace together with delay/jitter/loss, an unreadable
// trace) are refused by to_delay_line() with a message naming the flag.

#include "common/netsim/delay_line.h"
#include "common/netsim/link_impairment.h"

#include <CLI/CLI.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace hvss::netsim {

struct NetsimFlags {
  double delay_ms = 0;
  double jitter_ms = 0;
  std::string jitter_dist = "uniform";
  double jitter_mean_ms = 0;
  double loss = 0;
  double loss_burst = 1;
  bool reorder = false;
  std::string trace_file;
  std::uint64_t seed = 1;
  std::string direction = "both";
  bool given = false;  // set by parsing when any --net-* flag other than --net-direction is used
};

// Registers the flags above on `app` (in an option group "Latency injection"). `directions`
// are the accepted --net-direction values, the first being the default.
void add_netsim_flags(CLI::App& app, NetsimFlags& flags, std::vector<std::string> directions);

// The delay line the flags describe, or nullopt when none was given. Throws
// std::invalid_argument naming the flag for a combination the delay line cannot honour, and
// std::runtime_error naming the file (and line) for a bad --net-trace.
std::optional<DelayLineConfig> to_delay_line(const NetsimFlags& flags);

}  // namespace hvss::netsim

namespace hvss::netsim {

// Client and server: --net-direction in | out | both onto a participant's impairment (nothing
// when no flag was given). Throws like to_delay_line().
LinkImpairment to_impairment(const NetsimFlags& flags);

}  // namespace hvss::netsim
