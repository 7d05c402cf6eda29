#pragma once
// A small blocking HTTP/1.1 and WebSocket (RFC 6455) client for the tests and benchmarks that talk
// to hvss-view and to Chromium's DevTools endpoint on loopback: plain TCP, no TLS, every read with
// a timeout. Header-only, POSIX sockets, no dependencies beyond the standard library.
//
//   auto r = http_get("127.0.0.1", port, "/stats.json");           // status, headers, body
//   WebSocket ws("127.0.0.1", port, "/ws?token=T");                 // throws if not upgraded
//   ws.send_text("{\"ack\":5}");  auto m = ws.receive(1s);          // nullopt: timeout or closed

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace hvss::testing {

// A connected TCP socket, closed when it goes.
class TcpSocket {
 public:
  TcpSocket(const std::string& host, uint16_t port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd_ < 0) throw std::runtime_error("socket: " + std::string(std::strerror(errno)));
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    if (inet_pton(AF_INET, host.c_str(), &a.sin_addr) != 1) {
      ::close(fd_);
      throw std::runtime_error("not an IPv4 address: " + host);
    }
    if (::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
      const std::string why = std::strerror(errno);
      ::close(fd_);
      throw std::runtime_error("connect " + host + ":" + std::to_string(port) + ": " + why);
    }
    int one = 1;
    setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  }
  ~TcpSocket() {
    if (fd_ >= 0) ::close(fd_);
  }
  TcpSocket(const TcpSocket&) = delete;
  TcpSocket& operator=(const TcpSocket&) = delete;

  void send_all(const void* data, std::size_t n) {
    const auto* p = static_cast<const char*>(data);
    while (n > 0) {
      const ssize_t w = ::send(fd_, p, n, MSG_NOSIGNAL);
      if (w <= 0) throw std::runtime_error("send: " + std::string(std::strerror(errno)));
      p += w;
      n -= static_cast<std::size_t>(w);
    }
  }
  void send_all(const std::string& s) { send_all(s.data(), s.size()); }

  // Up to `max` bytes; 0 when the peer closed; nullopt on timeout.
  std::optional<std::size_t> receive_some(char* buf, std::size_t max,
                                          std::chrono::milliseconds timeout) {
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(timeout.count()));
    if (r == 0) return std::nullopt;
    if (r < 0) throw std::runtime_error("poll: " + std::string(std::strerror(errno)));
    const ssize_t n = ::recv(fd_, buf, max, 0);
    if (n < 0) return std::size_t{0};  // reset by the peer: closed
    return static_cast<std::size_t>(n);
  }

  int fd() const { return fd_; }

 private:
  int fd_ = -1;
};

// Buffered reads on a TcpSocket with one overall deadline per call.
class Reader {
 public:
  explicit Reader(TcpSocket& s) : s_(s) {}
  // Exactly n bytes, or false (timeout or closed).
  bool read(std::size_t n, std::string& out, std::chrono::steady_clock::time_point deadline) {
    while (buf_.size() < n) {
      if (!fill(deadline)) return false;
    }
    out.assign(buf_, 0, n);
    buf_.erase(0, n);
    return true;
  }
  // Up to and including `delim`.
  bool read_until(const std::string& delim, std::string& out,
                  std::chrono::steady_clock::time_point deadline) {
    for (;;) {
      const auto at = buf_.find(delim);
      if (at != std::string::npos) {
        out.assign(buf_, 0, at + delim.size());
        buf_.erase(0, at + delim.size());
        return true;
      }
      if (!fill(deadline)) return false;
    }
  }
  const std::string& buffer() const { return buf_; }
  void consume(std::size_t n) { buf_.erase(0, n); }
  bool closed() const { return closed_; }
  // Reads whatever arrives before the deadline; false on timeout or close.
  bool fill(std::chrono::steady_clock::time_point deadline) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0 || closed_) return false;
    std::array<char, 65536> tmp{};
    const auto n = s_.receive_some(tmp.data(), tmp.size(), left);
    if (!n) return false;
    if (*n == 0) {
      closed_ = true;
      return false;
    }
    buf_.append(tmp.data(), *n);
    return true;
  }

 private:
  TcpSocket& s_;
  std::string buf_;
  bool closed_ = false;
};

struct HttpResponse {
  int status = 0;  // 0: no response (timeout, connection closed)
  std::string headers;
  std::string body;
};

// One GET with Connection: close; the body up to the peer's close or Content-Length.
inline HttpResponse http_get(const std::string& host, uint16_t port, const std::string& path,
                             const std::string& extra_headers = "",
                             std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
  TcpSocket s(host, port);
  s.send_all("GET " + path + " HTTP/1.1\r\nHost: " + host + ":" + std::to_string(port) +
             "\r\nConnection: close\r\n" + extra_headers + "\r\n");
  Reader r(s);
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  HttpResponse out;
  if (!r.read_until("\r\n\r\n", out.headers, deadline)) return out;
  if (out.headers.size() > 12) out.status = std::atoi(out.headers.c_str() + 9);
  std::size_t length = std::string::npos;
  std::string lower = out.headers;
  for (auto& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (const auto at = lower.find("content-length:"); at != std::string::npos)
    length = std::stoul(lower.substr(at + 15));
  if (length != std::string::npos) {
    r.read(length, out.body, deadline);
  } else {
    std::string chunk;
    while (r.read(1, chunk, deadline)) out.body += chunk;
  }
  return out;
}

class WebSocket {
 public:
  struct Message {
    bool binary = false;
    std::string data;
  };

  // Opens the socket; throws std::runtime_error with the server's status line if it is not
  // upgraded (e.g. 403).
  WebSocket(const std::string& host, uint16_t port, const std::string& path,
            const std::string& extra_headers = "",
            std::chrono::milliseconds timeout = std::chrono::seconds(10))
      : socket_(host, port), reader_(socket_) {
    std::array<unsigned char, 16> key{};
    std::random_device rd;
    for (auto& k : key) k = static_cast<unsigned char>(rd());
    socket_.send_all("GET " + path + " HTTP/1.1\r\nHost: " + host + ":" + std::to_string(port) +
                     "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: " +
                     base64(key.data(), key.size()) + "\r\nSec-WebSocket-Version: 13\r\n" +
                     extra_headers + "\r\n");
    std::string head;
    if (!reader_.read_until("\r\n\r\n", head, std::chrono::steady_clock::now() + timeout))
      throw std::runtime_error("no WebSocket handshake response from " + path);
    status_line_ = head.substr(0, head.find("\r\n"));
    if (status_line_.find(" 101") == std::string::npos)
      throw std::runtime_error("not upgraded: " + status_line_);
  }

  void send_text(const std::string& s) { send_frame(0x1, s); }
  void send_binary(const std::string& s) { send_frame(0x2, s); }
  void send_frame(int opcode, const std::string& payload, bool fin = true) {
    std::string f;
    f += static_cast<char>((fin ? 0x80 : 0) | opcode);
    const std::size_t n = payload.size();
    if (n < 126) {
      f += static_cast<char>(0x80 | n);
    } else if (n < 65536) {
      f += static_cast<char>(0x80 | 126);
      f += static_cast<char>(n >> 8);
      f += static_cast<char>(n & 0xff);
    } else {
      f += static_cast<char>(0x80 | 127);
      for (int i = 7; i >= 0; --i) f += static_cast<char>((n >> (8 * i)) & 0xff);
    }
    std::array<unsigned char, 4> mask{};
    std::random_device rd;
    for (auto& m : mask) m = static_cast<unsigned char>(rd());
    f.append(reinterpret_cast<const char*>(mask.data()), 4);
    for (std::size_t i = 0; i < n; ++i)
      f += static_cast<char>(payload[i] ^ static_cast<char>(mask[i % 4]));
    socket_.send_all(f);
  }

  // The next whole message (pings answered, fragments joined); nullopt on timeout or once the
  // peer closed (closed() then says so, close_code() why). A frame is taken from the stream only
  // once it is complete, so a timeout never loses part of one.
  std::optional<Message> receive(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      Frame f;
      while (!parse(f)) {
        if (!reader_.fill(deadline)) {
          if (reader_.closed()) closed_ = true;
          return std::nullopt;
        }
      }
      reader_.consume(f.size);
      if (f.opcode == 0x8) {  // close
        closed_ = true;
        if (f.payload.size() >= 2)
          close_code_ = (static_cast<unsigned char>(f.payload[0]) << 8) |
                        static_cast<unsigned char>(f.payload[1]);
        return std::nullopt;
      }
      if (f.opcode == 0x9) {  // ping
        send_frame(0xA, f.payload);
        continue;
      }
      if (f.opcode == 0xA) continue;  // pong
      if (f.opcode != 0x0) {
        partial_ = Message{f.opcode == 0x2, {}};
      }
      partial_.data += f.payload;
      if (f.fin) return std::exchange(partial_, Message{});
    }
  }

  bool closed() const { return closed_ || reader_.closed(); }
  int close_code() const { return close_code_; }
  const std::string& status_line() const { return status_line_; }
  int fd() const { return socket_.fd(); }

  static std::string base64(const unsigned char* p, std::size_t n) {
    static constexpr char k[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (std::size_t i = 0; i < n; i += 3) {
      const uint32_t v = (static_cast<uint32_t>(p[i]) << 16) |
                         (i + 1 < n ? static_cast<uint32_t>(p[i + 1]) << 8 : 0) |
                         (i + 2 < n ? p[i + 2] : 0);
      out += k[(v >> 18) & 63];
      out += k[(v >> 12) & 63];
      out += i + 1 < n ? k[(v >> 6) & 63] : '=';
      out += i + 2 < n ? k[v & 63] : '=';
    }
    return out;
  }

 private:
  struct Frame {
    int opcode = 0;
    bool fin = false;
    std::size_t size = 0;  // header + payload bytes in the stream
    std::string payload;
  };
  // One frame from the front of the buffer, if it is all there.
  bool parse(Frame& f) const {
    const std::string& b = reader_.buffer();
    if (b.size() < 2) return false;
    const auto b0 = static_cast<unsigned char>(b[0]), b1 = static_cast<unsigned char>(b[1]);
    std::size_t at = 2;
    uint64_t n = b1 & 0x7f;
    if (n == 126) {
      if (b.size() < 4) return false;
      n = (static_cast<uint64_t>(static_cast<unsigned char>(b[2])) << 8) |
          static_cast<unsigned char>(b[3]);
      at = 4;
    } else if (n == 127) {
      if (b.size() < 10) return false;
      n = 0;
      for (int i = 0; i < 8; ++i) n = (n << 8) | static_cast<unsigned char>(b[2 + i]);
      at = 10;
    }
    const bool masked = (b1 & 0x80) != 0;
    const std::size_t mask_at = at;
    if (masked) at += 4;
    if (b.size() < at + n) return false;
    f.opcode = b0 & 0x0f;
    f.fin = (b0 & 0x80) != 0;
    f.size = at + static_cast<std::size_t>(n);
    f.payload.assign(b, at, static_cast<std::size_t>(n));
    if (masked) {
      for (std::size_t i = 0; i < f.payload.size(); ++i) f.payload[i] ^= b[mask_at + i % 4];
    }
    return true;
  }

  TcpSocket socket_;
  Reader reader_;
  std::string status_line_;
  Message partial_;
  bool closed_ = false;
  int close_code_ = 0;
};

}  // namespace hvss::testing
