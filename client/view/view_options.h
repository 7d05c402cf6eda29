#pragma once
// hvss-view's access rules (docs/VIEW.md, "Access"), as pure functions the web server and the
// command line share: where it listens, whether that address needs a token, and how a request
// proves it has the token (URL argument ?token=, or the cookie the page was given with it).

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace hvss::view {

struct ListenAddress {
  std::string host = "127.0.0.1";  // an IPv4 or IPv6 address (no brackets)
  uint16_t port = 8080;            // 0: the kernel picks one
};

// "HOST:PORT" or "[IPV6]:PORT"; "localhost" means 127.0.0.1. Throws std::invalid_argument
// saying what is wrong (no port, port out of range, a host that is not an IP address).
ListenAddress parse_listen(std::string_view text);

// 127.0.0.0/8 or ::1.
bool is_loopback(const std::string& host);

// A token is 8-128 characters of [A-Za-z0-9._~-] (safe in a URL and a cookie unescaped); nullopt
// if it is acceptable, else why not.
std::optional<std::string> token_problem(std::string_view token);

// Compares in time independent of where they differ.
bool token_matches(std::string_view expected, std::string_view given);

inline constexpr std::string_view kTokenCookie = "hvss_token";

// The hvss_token value of a Cookie header ("a=1; hvss_token=XYZ"), if any.
std::optional<std::string_view> cookie_token(std::string_view cookie_header);

}  // namespace hvss::view
