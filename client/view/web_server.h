#pragma once
// hvss-view's HTTP + WebSocket server (libwebsockets 4.1, one service thread: the caller of run()).
//
// HTTP: GET of the page's files only (page_assets.h), each answered from memory, plus /stats.json
// (the viewer's figures). WebSocket: /ws, the page protocol of session_model.h. With a token
// (--token, required off loopback: view_options.h) every request must carry it, as ?token= or as
// the cookie the page was served with; one without it gets 403 and an empty body, and a socket
// upgrade without it is refused the same way. A socket upgrade whose Origin is not this server's
// own address is refused too (another web site in the user's browser cannot read the session).
//
// Per connection, what is sent is decided when the socket can take more (latest-state
// coalescing, session_model.h): at most one mesh message in flight until the page acknowledges
// it ({"ack": step}), at most one state message in flight until the page says it handled it
// ({"seen": n}) and at most one per 1 / state_rate_hz, and nothing queued beyond the one message
// being written. A browser reads a socket eagerly into its own queue, so only the page's answers
// (not the socket's back-pressure) can tell the viewer that the page keeps up. A page that takes
// longer gets fewer, larger mesh messages. Anything else a page sends (not text, not that JSON,
// longer than 256 bytes) closes its socket alone (close code 1008).
//
// The feed's listener threads wake the service thread through Wakeup after every mesh update;
// a timer at the state rate covers the rest.

#include "client/view/page_assets.h"
#include "client/view/session_feed.h"
#include "client/view/view_options.h"

#include <nlohmann/json.hpp>

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>

struct lws_context;

namespace hvss::view {

struct WebServerOptions {
  ListenAddress listen;
  std::string token;  // empty: none (loopback only)
  double state_rate_hz = 30;
  std::size_t max_connections = 64;
  double ack_timeout_s = 2.0;     // a message not acknowledged by then no longer holds the next
  double report_period_s = 10.0;  // the status log line
};

struct WebServerStats {
  uint64_t http_requests = 0, http_forbidden = 0, http_not_found = 0;
  uint64_t sockets_opened = 0, sockets_refused = 0, sockets_closed_malformed = 0;
  std::size_t connections = 0, peak_connections = 0;
  uint64_t hello_messages = 0, mesh_messages = 0, state_messages = 0, acks = 0;
  uint64_t ack_timeouts = 0;
  uint64_t bytes_sent = 0;
  // Server step end -> the page acknowledged having applied it (same host), ms.
  uint64_t latency_samples = 0;
  double latency_ms_median = 0, latency_ms_p99 = 0, latency_ms_max = 0;
};

// Lets any thread wake the service thread (lws_cancel_service) while a server is attached.
class Wakeup {
 public:
  void notify() const;
  void attach(lws_context* context);
  void detach();

 private:
  mutable std::mutex mu_;
  lws_context* context_ = nullptr;
};

class WebServer {
 public:
  // Listens at once; throws std::runtime_error when it cannot (address in use, not local).
  WebServer(const WebServerOptions& options, const PageAssets& assets, const SessionFeed& feed,
            Wakeup& wakeup);
  ~WebServer();
  WebServer(const WebServer&) = delete;
  WebServer& operator=(const WebServer&) = delete;

  uint16_t port() const;  // the port it listens on (the kernel's pick for port 0)
  // Serves until `stop` is set or duration_s (> 0) has passed; checks at least at the state rate.
  void run(const std::atomic<bool>& stop, double duration_s = 0);
  // The service thread's figures: call from that thread, or after run() returned.
  WebServerStats stats() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

// The server's figures and the feed's (session state, meshes applied, transport drops) as JSON:
// /stats.json and hvss-view --summary-json.
nlohmann::json figures_json(const WebServerStats& stats, const SessionFeed& feed);

}  // namespace hvss::view
