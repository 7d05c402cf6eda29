#include "client/view/web_server.h"

#include "common/stats/log_histogram.h"
#include "common/transport/clock.h"

#include <libwebsockets.h>
#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include <arpa/inet.h>

#include <array>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string_view>

namespace hvss::view {

void Wakeup::notify() const {
  const std::lock_guard lock(mu_);
  if (context_) lws_cancel_service(context_);
}

void Wakeup::attach(lws_context* context) {
  const std::lock_guard lock(mu_);
  context_ = context;
}

void Wakeup::detach() {
  const std::lock_guard lock(mu_);
  context_ = nullptr;
}

namespace {

constexpr std::size_t kMaxReceive = 256;        // bytes of one page message
constexpr std::size_t kHttpChunk = 16 * 1024;   // bytes per HTTP body write
constexpr std::size_t kMaxHeader = 4096;        // a Cookie or Host header longer is refused
constexpr const char* kProtocol = "hvss-view";  // the WebSocket subprotocol (and HTTP)
constexpr const char* kSecurityPolicy =
    "default-src 'self'; img-src 'self' data: blob:; connect-src 'self'; style-src 'self'; "
    "script-src 'self'; frame-ancestors 'none'; base-uri 'none'; form-action 'none'";

struct Connection {
  Cursor cursor;
  std::vector<unsigned char> buf;  // LWS_PRE headroom + the message being written
  bool mesh_in_flight = false;
  uint64_t mesh_step = 0;
  int64_t mesh_sent_ns = 0;
  int64_t last_state_ns = 0;
  uint64_t state_seq = 0;  // state messages sent
  bool state_in_flight = false;
  std::string rx;  // a message arriving in fragments
};

struct Transfer {
  std::shared_ptr<const std::string> body;
  std::size_t sent = 0;
};

std::string header(lws* wsi, lws_token_indexes h) {
  const int n = lws_hdr_total_length(wsi, h);
  if (n <= 0 || static_cast<std::size_t>(n) > kMaxHeader) return {};
  std::string out(static_cast<std::size_t>(n) + 1, '\0');
  if (lws_hdr_copy(wsi, out.data(), n + 1, h) < 0) return {};
  out.resize(static_cast<std::size_t>(n));
  return out;
}

void log_from_lws(int level, const char* line) {
  std::string_view s(line);
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.remove_suffix(1);
  if (level & LLL_ERR) {
    spdlog::error("libwebsockets: {}", s);
  } else {
    spdlog::warn("libwebsockets: {}", s);
  }
}

}  // namespace

struct WebServer::Impl {
  struct Timer {
    lws_sorted_usec_list_t sul{};
    Impl* impl = nullptr;
  };

  Impl(const WebServerOptions& o, const PageAssets& a, const SessionFeed& f, Wakeup& w)
      : options(o), assets(a), feed(f), wakeup(w) {
    state_period_ns = static_cast<int64_t>(std::llround(1e9 / std::max(1.0, o.state_rate_hz)));
    ack_timeout_ns = static_cast<int64_t>(std::llround(o.ack_timeout_s * 1e9));
    protocols[0] = {kProtocol, &Impl::callback, 0, 4096, 0, nullptr, 0};
    protocols[1] = {nullptr, nullptr, 0, 0, 0, nullptr, 0};
    lws_set_log_level(LLL_ERR | LLL_WARN, log_from_lws);
    lws_context_creation_info info{};
    info.port = o.listen.port;
    info.iface = o.listen.host.c_str();
    info.protocols = protocols.data();
    info.user = this;
    info.vhost_name = "hvss-view";
    info.server_string = "hvss-view";
    info.timeout_secs = 10;
    info.options = LWS_SERVER_OPTION_VALIDATE_UTF8 | LWS_SERVER_OPTION_FAIL_UPON_UNABLE_TO_BIND;
    in_addr v4{};
    if (inet_pton(AF_INET, o.listen.host.c_str(), &v4) == 1)
      info.options |= LWS_SERVER_OPTION_DISABLE_IPV6;
    context = lws_create_context(&info);
    if (!context) {
      throw std::runtime_error("hvss-view: cannot listen on " + o.listen.host + ":" +
                               std::to_string(o.listen.port) + " (address in use or not local?)");
    }
    lws_vhost* vhost = lws_get_vhost_by_name(context, "hvss-view");
    listen_port = vhost ? static_cast<uint16_t>(lws_get_vhost_listen_port(vhost)) : o.listen.port;
    timer.impl = this;
    last_report_ns = transport::monotonic_ns();
    wakeup.attach(context);
  }

  ~Impl() {
    wakeup.detach();
    lws_context_destroy(context);  // closes every connection (their callbacks run here)
  }

  static int callback(lws* wsi, lws_callback_reasons reason, void* user, void* in, size_t len) {
    auto* self = static_cast<Impl*>(lws_context_user(lws_get_context(wsi)));
    if (!self) return lws_callback_http_dummy(wsi, reason, user, in, len);
    switch (reason) {
      case LWS_CALLBACK_HTTP:
        return self->on_http(wsi, static_cast<const char*>(in));
      case LWS_CALLBACK_HTTP_WRITEABLE:
        return self->on_http_writable(wsi);
      case LWS_CALLBACK_CLOSED_HTTP:
        self->transfers.erase(wsi);
        break;
      case LWS_CALLBACK_HTTP_CONFIRM_UPGRADE:
        return self->on_upgrade(wsi);
      case LWS_CALLBACK_ESTABLISHED:
        self->connections.emplace(wsi, Connection{});
        ++self->stats.sockets_opened;
        self->stats.peak_connections =
            std::max(self->stats.peak_connections, self->connections.size());
        lws_callback_on_writable(wsi);
        return 0;
      case LWS_CALLBACK_CLOSED:
        spdlog::debug("viewer socket closed");
        self->connections.erase(wsi);
        return 0;
      case LWS_CALLBACK_SERVER_WRITEABLE:
        return self->on_writable(wsi);
      case LWS_CALLBACK_RECEIVE:
        return self->on_receive(wsi, in, len);
      case LWS_CALLBACK_EVENT_WAIT_CANCELLED:
        lws_callback_on_writable_all_protocol(self->context, self->protocols.data());
        return 0;
      default:
        break;
    }
    return lws_callback_http_dummy(wsi, reason, user, in, len);
  }

  // ?token= or the cookie; always true without a token.
  bool authorised(lws* wsi) const {
    if (options.token.empty()) return true;
    std::array<char, 256> buf{};
    if (const char* v = lws_get_urlarg_by_name(wsi, "token=", buf.data(), buf.size());
        v && token_matches(options.token, v))
      return true;
    const std::string cookie = header(wsi, WSI_TOKEN_HTTP_COOKIE);
    const auto t = cookie_token(cookie);
    return t && token_matches(options.token, *t);
  }

  // A browser's socket must come from this server's own page: Origin (when sent) = our Host.
  bool origin_ok(lws* wsi) const {
    const std::string origin = header(wsi, WSI_TOKEN_ORIGIN);
    return origin.empty() || origin == "http://" + header(wsi, WSI_TOKEN_HOST);
  }

  // Status line and headers; `body` follows in HTTP_WRITEABLE. Returns the callback's result.
  int respond(lws* wsi, unsigned status, const std::string& type,
              std::shared_ptr<const std::string> body, bool set_cookie) {
    std::array<unsigned char, LWS_PRE + 2048> head{};
    unsigned char* start = head.data() + LWS_PRE;
    unsigned char* p = start;
    unsigned char* end = head.data() + head.size() - 1;
    const auto add = [&](const char* name, const std::string& value) {
      return lws_add_http_header_by_name(wsi, reinterpret_cast<const unsigned char*>(name),
                                         reinterpret_cast<const unsigned char*>(value.data()),
                                         static_cast<int>(value.size()), &p, end) == 0;
    };
    const std::string cookie =
        std::string(kTokenCookie) + "=" + options.token + "; Path=/; HttpOnly; SameSite=Strict";
    if (lws_add_http_common_headers(wsi, status, type.c_str(), body ? body->size() : 0, &p, end) ||
        !add("cache-control:", "no-store") || !add("x-content-type-options:", "nosniff") ||
        !add("referrer-policy:", "no-referrer") ||
        !add("content-security-policy:", kSecurityPolicy) ||
        // Cross-origin isolated: the page's performance.now() then resolves microseconds, which
        // its per-update work figure needs (every resource is this server's own).
        !add("cross-origin-opener-policy:", "same-origin") ||
        !add("cross-origin-embedder-policy:", "require-corp") ||
        (set_cookie && !add("set-cookie:", cookie)) ||
        lws_finalize_write_http_header(wsi, start, &p, end))
      return 1;
    if (!body || body->empty()) return lws_http_transaction_completed(wsi) ? -1 : 0;
    transfers[wsi] = {std::move(body), 0};
    lws_callback_on_writable(wsi);
    return 0;
  }

  int on_http(lws* wsi, const char* uri) {
    ++stats.http_requests;
    if (!authorised(wsi)) {
      ++stats.http_forbidden;
      return respond(wsi, HTTP_STATUS_FORBIDDEN, "text/plain", nullptr, false);
    }
    if (lws_hdr_total_length(wsi, WSI_TOKEN_GET_URI) <= 0)
      return respond(wsi, HTTP_STATUS_METHOD_NOT_ALLOWED, "text/plain", nullptr, false);
    const std::string_view path = uri ? uri : "";
    if (path == "/stats.json") {
      return respond(wsi, HTTP_STATUS_OK, "application/json",
                     std::make_shared<const std::string>(stats_json()), false);
    }
    const Asset* a = assets.find(path);
    if (!a) {
      ++stats.http_not_found;
      return respond(wsi, HTTP_STATUS_NOT_FOUND, "text/plain", nullptr, false);
    }
    return respond(wsi, HTTP_STATUS_OK, a->content_type, a->body, !options.token.empty());
  }

  int on_http_writable(lws* wsi) {
    const auto it = transfers.find(wsi);
    if (it == transfers.end()) return 0;
    Transfer& t = it->second;
    const std::size_t n = std::min(kHttpChunk, t.body->size() - t.sent);
    const bool last = t.sent + n == t.body->size();
    std::vector<unsigned char>& buf = http_buf;
    buf.assign(LWS_PRE, 0);
    buf.insert(buf.end(), t.body->begin() + static_cast<std::ptrdiff_t>(t.sent),
               t.body->begin() + static_cast<std::ptrdiff_t>(t.sent + n));
    if (lws_write(wsi, buf.data() + LWS_PRE, n, last ? LWS_WRITE_HTTP_FINAL : LWS_WRITE_HTTP) <
        static_cast<int>(n))
      return -1;
    stats.bytes_sent += n;
    t.sent += n;
    if (!last) {
      lws_callback_on_writable(wsi);
      return 0;
    }
    transfers.erase(it);
    return lws_http_transaction_completed(wsi) ? -1 : 0;
  }

  // The socket upgrade: token, path, origin and room. > 0 after writing a refusal ourselves.
  int on_upgrade(lws* wsi) {
    unsigned status = 0;
    if (!authorised(wsi)) {
      status = HTTP_STATUS_FORBIDDEN;
      ++stats.http_forbidden;
    } else if (header(wsi, WSI_TOKEN_GET_URI) != "/ws") {
      status = HTTP_STATUS_NOT_FOUND;
    } else if (!origin_ok(wsi)) {
      status = HTTP_STATUS_FORBIDDEN;
    } else if (connections.size() >= options.max_connections) {
      status = HTTP_STATUS_SERVICE_UNAVAILABLE;
    }
    if (status == 0) return 0;
    ++stats.sockets_refused;
    std::array<unsigned char, LWS_PRE + 512> head{};
    unsigned char* start = head.data() + LWS_PRE;
    unsigned char* p = start;
    if (lws_add_http_common_headers(wsi, status, "text/plain", 0, &p, head.data() + head.size()) ||
        lws_finalize_write_http_header(wsi, start, &p, head.data() + head.size()))
      return -1;
    return 1;
  }

  int close_malformed(lws* wsi) {
    ++stats.sockets_closed_malformed;
    static constexpr std::string_view kWhy = "malformed message";
    lws_close_reason(wsi, LWS_CLOSE_STATUS_POLICY_VIOLATION,
                     reinterpret_cast<unsigned char*>(const_cast<char*>(kWhy.data())), kWhy.size());
    spdlog::info("closed a viewer socket: malformed message");
    return -1;
  }

  // The page sends only {"ack": step} after applying a mesh message and {"seen": n} after
  // handling state message n.
  int on_receive(lws* wsi, const void* in, size_t len) {
    const auto it = connections.find(wsi);
    if (it == connections.end()) return -1;
    Connection& c = it->second;
    if (lws_frame_is_binary(wsi) || c.rx.size() + len > kMaxReceive) return close_malformed(wsi);
    c.rx.append(static_cast<const char*>(in), len);
    if (!lws_is_final_fragment(wsi) || lws_remaining_packet_payload(wsi) > 0) return 0;
    const auto j = nlohmann::json::parse(c.rx, nullptr, false);
    c.rx.clear();
    if (!j.is_object() || j.size() != 1) return close_malformed(wsi);
    if (const auto seen = j.find("seen"); seen != j.end()) {
      if (!seen->is_number_unsigned()) return close_malformed(wsi);
      if (c.state_in_flight && seen->get<uint64_t>() == c.state_seq) {
        c.state_in_flight = false;
        lws_callback_on_writable(wsi);
      }
      return 0;
    }
    if (!j.contains("ack") || !j["ack"].is_number_unsigned()) return close_malformed(wsi);
    const auto step = j["ack"].get<uint64_t>();
    ++stats.acks;
    if (c.mesh_in_flight && step == c.mesh_step) {
      c.mesh_in_flight = false;
      const auto t =
          feed.with_model([step](const SessionModel& m) { return m.server_time_of(step); });
      if (t) latency_ms.add(static_cast<double>(transport::monotonic_ns() - *t) * 1e-6);
      lws_callback_on_writable(wsi);
    }
    return 0;
  }

  // One message per call: hello, else a mesh message (none in flight), else a due state message.
  int on_writable(lws* wsi) {
    const auto it = connections.find(wsi);
    if (it == connections.end()) return 0;
    Connection& c = it->second;
    const int64_t now = transport::monotonic_ns();
    if (c.mesh_in_flight && now - c.mesh_sent_ns > ack_timeout_ns) {
      c.mesh_in_flight = false;
      ++stats.ack_timeouts;
    }
    if (c.state_in_flight && now - c.last_state_ns > ack_timeout_ns) {
      c.state_in_flight = false;
      ++stats.ack_timeouts;
    }
    enum class Kind { kNone, kHello, kMesh, kState } kind = Kind::kNone;
    c.buf.assign(LWS_PRE, 0);
    std::string text;
    uint64_t step = 0;
    ViewerFigures figures{connections.size(), std::nullopt};
    if (latency_ms.count() > 0) figures.latency_ms_median = latency_ms.quantile(0.5);
    feed.with_model([&](const SessionModel& m) {
      if (m.hello(c.cursor, text)) {
        kind = Kind::kHello;
      } else if (!c.mesh_in_flight && m.mesh(c.cursor, c.buf, step)) {
        kind = Kind::kMesh;
      } else if (!c.state_in_flight && now - c.last_state_ns >= state_period_ns) {
        m.state(c.cursor, now, c.state_seq + 1, figures, text);
        kind = Kind::kState;
      }
    });
    if (kind == Kind::kNone) return 0;
    if (kind != Kind::kMesh) c.buf.insert(c.buf.end(), text.begin(), text.end());
    const std::size_t n = c.buf.size() - LWS_PRE;
    const int written = lws_write(wsi, c.buf.data() + LWS_PRE, n,
                                  kind == Kind::kMesh ? LWS_WRITE_BINARY : LWS_WRITE_TEXT);
    spdlog::debug("viewer socket: message kind {} of {} bytes, written {}", static_cast<int>(kind),
                  n, written);
    if (written < static_cast<int>(n)) return -1;
    stats.bytes_sent += n;
    switch (kind) {
      case Kind::kHello:
        ++stats.hello_messages;
        break;
      case Kind::kMesh:
        ++stats.mesh_messages;
        c.mesh_in_flight = true;
        c.mesh_step = step;
        c.mesh_sent_ns = now;
        break;
      case Kind::kState:
        ++stats.state_messages;
        c.last_state_ns = now;
        ++c.state_seq;
        c.state_in_flight = true;
        break;
      case Kind::kNone:
        break;
    }
    lws_callback_on_writable(wsi);  // there may be more: the next call decides
    return 0;
  }

  WebServerStats snapshot() const {
    WebServerStats s = stats;
    s.connections = connections.size();
    s.latency_samples = latency_ms.count();
    if (s.latency_samples > 0) {
      s.latency_ms_median = latency_ms.quantile(0.5);
      s.latency_ms_p99 = latency_ms.quantile(0.99);
      s.latency_ms_max = latency_ms.max();
    }
    return s;
  }

  std::string stats_json() const { return figures_json(snapshot(), feed).dump(); }

  static void on_timer(lws_sorted_usec_list_t* sul) {
    Impl* self = lws_container_of(sul, Timer, sul)->impl;
    lws_callback_on_writable_all_protocol(self->context, self->protocols.data());
    const int64_t now = transport::monotonic_ns();
    if (static_cast<double>(now - self->last_report_ns) * 1e-9 >= self->options.report_period_s)
      self->report(now);
    self->schedule();
  }

  void schedule() {
    lws_sul_schedule(context, 0, &timer.sul, &Impl::on_timer,
                     static_cast<lws_usec_t>(state_period_ns / 1000));
  }

  void report(int64_t now) {
    const WebServerStats s = snapshot();
    const double dt = static_cast<double>(now - last_report_ns) * 1e-9;
    spdlog::info(
        "viewers {} (peak {}): {:.1f} mesh and {:.1f} state messages/s, {:.1f} kB/s, step -> page "
        "median {:.1f} ms ({} samples), {} sockets closed as malformed, {} requests refused",
        s.connections, s.peak_connections,
        static_cast<double>(s.mesh_messages - reported.mesh_messages) / dt,
        static_cast<double>(s.state_messages - reported.state_messages) / dt,
        static_cast<double>(s.bytes_sent - reported.bytes_sent) / dt * 1e-3, s.latency_ms_median,
        s.latency_samples, s.sockets_closed_malformed, s.http_forbidden + s.sockets_refused);
    reported = s;
    last_report_ns = now;
  }

  WebServerOptions options;
  const PageAssets& assets;
  const SessionFeed& feed;
  Wakeup& wakeup;
  std::array<lws_protocols, 2> protocols{};
  lws_context* context = nullptr;
  uint16_t listen_port = 0;
  int64_t state_period_ns = 0, ack_timeout_ns = 0;
  int64_t last_report_ns = 0;
  Timer timer;
  std::map<lws*, Connection> connections;
  std::map<lws*, Transfer> transfers;
  std::vector<unsigned char> http_buf;
  WebServerStats stats, reported;
  stats::LogHistogram latency_ms{0.001, 1e6, 0.01};
};

WebServer::WebServer(const WebServerOptions& options, const PageAssets& assets,
                     const SessionFeed& feed, Wakeup& wakeup)
    : impl_(std::make_unique<Impl>(options, assets, feed, wakeup)) {}

WebServer::~WebServer() = default;

uint16_t WebServer::port() const { return impl_->listen_port; }

void WebServer::run(const std::atomic<bool>& stop, double duration_s) {
  impl_->schedule();
  const int64_t end = duration_s > 0 ? transport::monotonic_ns() +
                                           static_cast<int64_t>(std::llround(duration_s * 1e9))
                                     : INT64_MAX;
  while (!stop.load(std::memory_order_relaxed) && transport::monotonic_ns() < end) {
    if (lws_service(impl_->context, 0) < 0) break;
  }
  lws_sul_cancel(&impl_->timer.sul);
}

WebServerStats WebServer::stats() const { return impl_->snapshot(); }

nlohmann::json figures_json(const WebServerStats& s, const SessionFeed& feed) {
  nlohmann::json j = {{"http_requests", s.http_requests},
                      {"http_forbidden", s.http_forbidden},
                      {"http_not_found", s.http_not_found},
                      {"sockets_opened", s.sockets_opened},
                      {"sockets_refused", s.sockets_refused},
                      {"sockets_closed_malformed", s.sockets_closed_malformed},
                      {"connections", s.connections},
                      {"peak_connections", s.peak_connections},
                      {"hello_messages", s.hello_messages},
                      {"mesh_messages", s.mesh_messages},
                      {"state_messages", s.state_messages},
                      {"acks", s.acks},
                      {"ack_timeouts", s.ack_timeouts},
                      {"bytes_sent", s.bytes_sent},
                      {"latency_ms",
                       {{"median", s.latency_ms_median},
                        {"p99", s.latency_ms_p99},
                        {"max", s.latency_ms_max},
                        {"count", s.latency_samples}}},
                      {"transport_drops", feed.drops().total()}};
  const int64_t now = transport::monotonic_ns();
  feed.with_model([&](const SessionModel& m) {
    j["generation"] = m.generation();
    j["session_state"] = m.session_state(now);
    j["keyframes_applied"] = m.receiver().stats().keyframes_applied;
    j["deltas_applied"] = m.receiver().stats().deltas_applied;
    j["deltas_rejected"] = m.receiver().stats().deltas_rejected_total();
  });
  return j;
}

}  // namespace hvss::view
