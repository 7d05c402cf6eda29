#pragma once
// Debian's Chromium, headless, for the browser tests (tests/view): SwiftShader's WebGL on the CPU,
// a fresh profile per instance, the DevTools protocol on a port the browser picks
// (--remote-debugging-port=0, read back from the profile's DevToolsActivePort). The browser runs
// in a process group of its own; when the object goes, the whole group is killed (SIGKILL) and
// every process still holding the profile folder too, so no test leaves a renderer or GPU
// process behind, whatever failed. Header-only; the process is a Child (child_process.h).

#include "tests/support/child_process.h"
#include "tests/support/ws_client.h"

#include <dirent.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

namespace hvss::testing {

inline const char* kChromium = "/usr/bin/chromium";

class Chromium {
 public:
  // Opens `url` in a `width` x `height` viewport; `profile` must be a fresh, empty folder.
  Chromium(const std::string& url, const std::filesystem::path& profile,
           const std::filesystem::path& log, int width = 1000, int height = 700)
      : profile_(profile),
        browser_(
            {kChromium, "--headless=new", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
             "--no-sandbox", "--disable-gpu-sandbox", "--no-first-run",
             "--disable-background-networking", "--disable-component-update", "--disable-sync",
             "--disable-extensions", "--mute-audio",
             // Nothing but loopback resolves: the page must work with no network beyond hvss-view.
             "--host-resolver-rules=MAP * ~NOTFOUND , EXCLUDE 127.0.0.1",
             "--user-data-dir=" + profile.string(), "--remote-debugging-port=0",
             "--window-size=" + std::to_string(width) + "," + std::to_string(height), url},
            log, {}, /*own_group=*/true) {}
  ~Chromium() { kill_all(); }
  Chromium(const Chromium&) = delete;
  Chromium& operator=(const Chromium&) = delete;

  static bool available() { return access(kChromium, X_OK) == 0; }
  bool started() const { return browser_.started(); }

  // The DevTools port, once the browser has written it; nullopt on timeout or exit.
  std::optional<uint16_t> devtools_port(std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      std::ifstream in(profile_ / "DevToolsActivePort");
      int port = 0;
      if (in >> port && port > 0) return static_cast<uint16_t>(port);
      if (browser_.wait(std::chrono::milliseconds(0))) return std::nullopt;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return std::nullopt;
  }

  // SIGKILL to the browser's group and to any process left with the profile on its command line;
  // reaps the browser. Idempotent.
  void kill_all() {
    browser_.kill_now();
    for (int round = 0; round < 20; ++round) {
      const auto left = processes_with(profile_.string());
      if (left.empty()) return;
      for (pid_t p : left) ::kill(p, SIGKILL);
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }

  // Processes whose command line contains `text` (this profile's folder: only our browser's).
  static std::vector<pid_t> processes_with(const std::string& text) {
    std::vector<pid_t> out;
    DIR* d = opendir("/proc");
    if (!d) return out;
    while (const dirent* e = readdir(d)) {
      const pid_t p = static_cast<pid_t>(std::atoi(e->d_name));
      if (p <= 0 || p == getpid()) continue;
      std::ifstream in("/proc/" + std::string(e->d_name) + "/cmdline");
      std::stringstream ss;
      ss << in.rdbuf();
      if (ss.str().find(text) != std::string::npos) out.push_back(p);
    }
    closedir(d);
    return out;
  }

 private:
  std::filesystem::path profile_;
  Child browser_;
};

// The DevTools protocol on the browser's first page target.
class DevTools {
 public:
  explicit DevTools(uint16_t port, std::chrono::milliseconds timeout = std::chrono::seconds(20)) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    std::string ws_url;
    while (ws_url.empty()) {
      const auto r = http_get("127.0.0.1", port, "/json/list");
      const auto targets = nlohmann::json::parse(r.body, nullptr, false);
      if (targets.is_array()) {
        for (const auto& t : targets) {
          if (t.value("type", "") == "page") ws_url = t.value("webSocketDebuggerUrl", "");
        }
      }
      if (ws_url.empty()) {
        if (std::chrono::steady_clock::now() > end)
          throw std::runtime_error("no DevTools page target: " + r.body);
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
    }
    const auto path_at = ws_url.find('/', std::string("ws://").size());
    ws_.emplace("127.0.0.1", port, ws_url.substr(path_at));
  }

  // The result of one command; throws std::runtime_error on an error reply or timeout.
  nlohmann::json call(const std::string& method,
                      const nlohmann::json& params = nlohmann::json::object(),
                      std::chrono::milliseconds timeout = std::chrono::seconds(30)) {
    const int id = ++id_;
    ws_->send_text(nlohmann::json{{"id", id}, {"method", method}, {"params", params}}.dump());
    const auto end = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          end - std::chrono::steady_clock::now());
      if (left.count() <= 0) throw std::runtime_error("DevTools " + method + ": no reply");
      const auto m = ws_->receive(left);
      if (!m) {
        if (ws_->closed()) throw std::runtime_error("DevTools socket closed during " + method);
        continue;
      }
      const auto j = nlohmann::json::parse(m->data, nullptr, false);
      if (!j.is_object() || j.value("id", 0) != id) continue;  // an event, or another reply
      if (j.contains("error"))
        throw std::runtime_error("DevTools " + method + ": " + j["error"].dump());
      return j["result"];
    }
  }

  // The value of a JavaScript expression (JSON-serialisable; promises awaited); throws with the
  // exception's text when it throws.
  nlohmann::json evaluate(const std::string& expression,
                          std::chrono::milliseconds timeout = std::chrono::seconds(30)) {
    const auto r = call(
        "Runtime.evaluate",
        {{"expression", expression}, {"returnByValue", true}, {"awaitPromise", true}}, timeout);
    if (r.contains("exceptionDetails"))
      throw std::runtime_error("JavaScript: " + expression + ": " + r["exceptionDetails"].dump());
    return r["result"].value("value", nlohmann::json());
  }

  // A PNG of the viewport (bytes).
  std::string screenshot() {
    const auto r = call("Page.captureScreenshot", {{"format", "png"}});
    return base64_decode(r.value("data", ""));
  }

  // Asks the browser to close (the Chromium object still kills what is left).
  void close_browser() {
    try {
      ws_->send_text(nlohmann::json{{"id", ++id_}, {"method", "Browser.close"}}.dump());
    } catch (const std::exception&) {
    }
  }

  static std::string base64_decode(const std::string& in) {
    auto value = [](char c) -> int {
      if (c >= 'A' && c <= 'Z') return c - 'A';
      if (c >= 'a' && c <= 'z') return c - 'a' + 26;
      if (c >= '0' && c <= '9') return c - '0' + 52;
      if (c == '+') return 62;
      if (c == '/') return 63;
      return -1;
    };
    std::string out;
    uint32_t acc = 0;
    int bits = 0;
    for (char c : in) {
      const int v = value(c);
      if (v < 0) continue;
      acc = (acc << 6) | static_cast<uint32_t>(v);
      bits += 6;
      if (bits >= 8) {
        bits -= 8;
        out += static_cast<char>((acc >> bits) & 0xff);
      }
    }
    return out;
  }

 private:
  std::optional<WebSocket> ws_;
  int id_ = 0;
};

}  // namespace hvss::testing
