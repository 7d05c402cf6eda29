// hvss-view-load: N scripted viewers of hvss-view (docs/VIEW.md, benchmarks). Each opens the page
// socket and reads the stream as the page does: it answers every mesh message with {"ack": step}
// and every state message with {"seen": n}, so the viewer paces it as it paces a browser; it does
// no rendering (20 rendering browsers would measure this machine's CPU, not hvss-view's).
//   hvss-view-load --port P [--token T] [--viewers 20] [--duration 20] [--summary-json FILE]
// Prints (and writes) per viewer and in total: messages by kind, bytes, rates.

#include "common/cli/command_line.h"
#include "common/cli/json_file.h"
#include "tests/support/ws_client.h"

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <cstring>
#include <iostream>
#include <thread>
#include <vector>

namespace {

struct Counts {
  uint64_t hello = 0, mesh = 0, state = 0, bytes = 0;
  bool closed = false;
  std::string error;
};

// The "n" of a state message without a JSON parse (the page parses; this measures the viewer).
std::optional<uint64_t> state_number(const std::string& text) {
  const auto at = text.find("\"n\":");
  if (at == std::string::npos) return std::nullopt;
  return std::strtoull(text.c_str() + at + 4, nullptr, 10);
}

void run_viewer(uint16_t port, const std::string& path, std::chrono::steady_clock::time_point end,
                Counts& c) {
  try {
    hvss::testing::WebSocket ws("127.0.0.1", port, path);
    while (std::chrono::steady_clock::now() < end) {
      const auto m = ws.receive(std::chrono::milliseconds(200));
      if (!m) {
        if (ws.closed()) {
          c.closed = true;
          return;
        }
        continue;
      }
      c.bytes += m->data.size();
      if (m->binary) {
        double step = 0;
        if (m->data.size() >= 16) std::memcpy(&step, m->data.data() + 8, sizeof step);
        ++c.mesh;
        ws.send_text("{\"ack\":" + std::to_string(static_cast<uint64_t>(step)) + "}");
      } else if (const auto n = state_number(m->data)) {
        ++c.state;
        ws.send_text("{\"seen\":" + std::to_string(*n) + "}");
      } else {
        ++c.hello;
      }
    }
  } catch (const std::exception& e) {
    c.error = e.what();
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "hvss-view-load: scripted viewers of hvss-view that read the stream as the page does",
      "hvss-view-load"};
  uint16_t port = 8080;
  std::string token, summary_file, log_level = "info";
  int viewers = 20;
  double duration_s = 20;
  app.add_option("--port", port, "hvss-view's port on 127.0.0.1")->capture_default_str();
  app.add_option("--token", token, "hvss-view's --token, if it has one");
  app.add_option("--viewers", viewers, "Sockets to open")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  app.add_option("--duration", duration_s, "Run time, s")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--summary-json", summary_file, "Write the counts as JSON");
  hvss::cli::add_log_level(app, log_level);
  if (auto code = hvss::cli::parse(app, argc, argv, log_level)) return *code;

  const std::string path = "/ws" + (token.empty() ? std::string() : "?token=" + token);
  const auto end = std::chrono::steady_clock::now() +
                   std::chrono::milliseconds(static_cast<int64_t>(duration_s * 1e3));
  std::vector<Counts> counts(static_cast<std::size_t>(viewers));
  std::vector<std::thread> threads;
  for (auto& c : counts) threads.emplace_back(run_viewer, port, path, end, std::ref(c));
  for (auto& t : threads) t.join();

  nlohmann::json per = nlohmann::json::array();
  Counts total;
  int failed = 0;
  for (const auto& c : counts) {
    per.push_back({{"hello", c.hello},
                   {"mesh", c.mesh},
                   {"state", c.state},
                   {"bytes", c.bytes},
                   {"closed", c.closed},
                   {"error", c.error}});
    total.hello += c.hello;
    total.mesh += c.mesh;
    total.state += c.state;
    total.bytes += c.bytes;
    failed += c.closed || !c.error.empty() ? 1 : 0;
  }
  const nlohmann::json j = {
      {"viewers", viewers},
      {"duration_s", duration_s},
      {"failed", failed},
      {"mesh_per_viewer_per_s", static_cast<double>(total.mesh) / viewers / duration_s},
      {"state_per_viewer_per_s", static_cast<double>(total.state) / viewers / duration_s},
      {"kbytes_per_viewer_per_s", static_cast<double>(total.bytes) / viewers / duration_s * 1e-3},
      {"per_viewer", per}};
  spdlog::info(
      "{} viewers for {} s: {:.1f} mesh and {:.1f} state messages/s and {:.1f} kB/s each, {} "
      "failed",
      viewers, duration_s, j["mesh_per_viewer_per_s"].get<double>(),
      j["state_per_viewer_per_s"].get<double>(), j["kbytes_per_viewer_per_s"].get<double>(),
      failed);
  if (!summary_file.empty()) hvss::cli::write_json(summary_file, j);
  return failed == 0 ? 0 : 1;
}
