// hvss-relay: bridges two DDS domains (or two sessions of one domain) for every hvss topic, each
// direction through a delay line (common/relay/relay.h), so any hvss participant can be put
// behind a slow, jittery or lossy "network" (netem is not available on these kernels).
//
//   hvss-server --domain 11 ...            hvss-client --server --domain 12 ...
//   hvss-relay --domain-a 11 --domain-b 12 --net-delay 50
//
// The --net-* flags are the same as hvss-client's and hvss-server's (netsim_flags.h); here
// --net-direction is a2b, b2a or both. Both programs' round trip then grows by twice the delay.
// Runs for --duration s, or until SIGINT/SIGTERM; prints per-topic counts at the end.

#include "common/cli/command_line.h"
#include "common/netsim/link_impairment.h"
#include "common/netsim/netsim_flags.h"
#include "common/relay/relay.h"

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <ctime>
#include <fstream>

int main(int argc, char** argv) {
  CLI::App app{"hvss-relay: bridges two DDS domains for every hvss topic through a delay line",
               "hvss-relay"};
  hvss::relay::RelayOptions options;
  double duration = 0;
  std::string summary_file, log_level = "info";
  bool same_session = true;
  app.add_option("--domain-a", options.domain_a, "DDS domain id of side A")->required();
  app.add_option("--domain-b", options.domain_b, "DDS domain id of side B")->required();
  app.add_option("--session-a", options.session_a, "Session (partition) on side A")
      ->capture_default_str();
  auto* session_b = app.add_option("--session-b", options.session_b,
                                   "Session (partition) on side B (default: side A's)");
  app.add_option("--duration", duration, "Run time, s (0: until SIGINT/SIGTERM)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--summary-json", summary_file, "Write per-topic counts (JSON) at the end");
  hvss::netsim::NetsimFlags flags;
  hvss::netsim::add_netsim_flags(app, flags, {"both", "a2b", "b2a"});
  hvss::cli::add_log_level(app, log_level);
  if (auto code = hvss::cli::parse(app, argc, argv, log_level)) return *code;
  same_session = session_b->count() == 0;
  if (same_session) options.session_b = options.session_a;

  // Blocked before any DDS thread exists, so every thread inherits the mask and the signals
  // wait for sigtimedwait below instead of killing the process.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  try {
    const auto line = hvss::netsim::to_delay_line(flags);
    if (line && flags.direction != "b2a") options.a_to_b = line;
    if (line && flags.direction != "a2b") options.b_to_a = line;
    spdlog::info("relay: A = domain {} session '{}', B = domain {} session '{}'", options.domain_a,
                 options.session_a, options.domain_b, options.session_b);
    const auto say = [](const char* dir, const auto& c) {
      if (c)
        spdlog::warn("relay {}: latency injection (degraded link): {}", dir,
                     hvss::netsim::describe(*c));
      else
        spdlog::info("relay {}: no added delay", dir);
    };
    say("A -> B", options.a_to_b);
    say("B -> A", options.b_to_a);
    hvss::relay::Relay relay(options);

    const auto end = duration > 0 ? std::chrono::steady_clock::now() +
                                        std::chrono::nanoseconds(std::llround(duration * 1e9))
                                  : std::chrono::steady_clock::time_point::max();
    bool by_signal = false;
    while (std::chrono::steady_clock::now() < end) {
      const timespec poll{0, 100'000'000};
      const int sig = sigtimedwait(&signals, nullptr, &poll);
      if (sig > 0 || (sig < 0 && errno != EAGAIN && errno != EINTR)) {
        by_signal = true;
        break;
      }
    }

    const auto s = relay.stats();
    nlohmann::json topics = nlohmann::json::object();
    for (std::size_t i = 0; i < hvss::transport::kKindCount; ++i) {
      const auto& info = hvss::transport::kind_info(static_cast<hvss::transport::Kind>(i + 1));
      nlohmann::json j;
      for (int d = 0; d < 2; ++d) {
        const auto& c = s.by_kind[i][static_cast<std::size_t>(d)];
        j[d == 0 ? "a_to_b" : "b_to_a"] = {{"received", c.received},
                                           {"forwarded", c.forwarded},
                                           {"lost", c.lost},
                                           {"refused", c.refused},
                                           {"failed", c.failed}};
        if (c.received > 0)
          spdlog::info("relay {} {}: {} received, {} forwarded, {} lost, {} refused, {} failed",
                       info.name, d == 0 ? "A -> B" : "B -> A", c.received, c.forwarded, c.lost,
                       c.refused, c.failed);
      }
      topics[std::string(info.name)] = j;
    }
    if (!summary_file.empty()) {
      std::ofstream out(summary_file);
      if (!out) throw std::runtime_error(summary_file + ": cannot write");
      out << nlohmann::json{{"stopped_by_signal", by_signal}, {"topics", topics}}.dump(2) << '\n';
    }
    return 0;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}
