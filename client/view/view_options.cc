#include "client/view/view_options.h"

#include <arpa/inet.h>

#include <charconv>
#include <stdexcept>

namespace hvss::view {

ListenAddress parse_listen(std::string_view text) {
  const auto colon = text.rfind(':');
  if (colon == std::string_view::npos || colon + 1 == text.size())
    throw std::invalid_argument("--listen '" + std::string(text) + "': expected HOST:PORT");
  std::string_view host = text.substr(0, colon), port = text.substr(colon + 1);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']')
    host = host.substr(1, host.size() - 2);
  unsigned value = 0;
  const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
  if (ec != std::errc() || end != port.data() + port.size() || value > 65535)
    throw std::invalid_argument("--listen '" + std::string(text) + "': port '" + std::string(port) +
                                "' is not 0-65535");
  ListenAddress out;
  out.host = host == "localhost" ? "127.0.0.1" : std::string(host);
  out.port = static_cast<uint16_t>(value);
  in_addr v4{};
  in6_addr v6{};
  if (inet_pton(AF_INET, out.host.c_str(), &v4) != 1 &&
      inet_pton(AF_INET6, out.host.c_str(), &v6) != 1)
    throw std::invalid_argument("--listen '" + std::string(text) + "': host '" + out.host +
                                "' is not an IP address");
  return out;
}

bool is_loopback(const std::string& host) {
  in_addr v4{};
  if (inet_pton(AF_INET, host.c_str(), &v4) == 1) return (ntohl(v4.s_addr) >> 24) == 127;
  in6_addr v6{};
  return inet_pton(AF_INET6, host.c_str(), &v6) == 1 && IN6_IS_ADDR_LOOPBACK(&v6);
}

std::optional<std::string> token_problem(std::string_view token) {
  if (token.size() < 8 || token.size() > 128)
    return "--token must be 8-128 characters (it has " + std::to_string(token.size()) + ")";
  for (char c : token) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '_' || c == '~' || c == '-';
    if (!ok) return std::string("--token may hold only A-Z a-z 0-9 . _ ~ - (it has '") + c + "')";
  }
  return std::nullopt;
}

bool token_matches(std::string_view expected, std::string_view given) {
  unsigned diff = expected.size() == given.size() ? 0u : 1u;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const char g = i < given.size() ? given[i] : '\0';
    diff |= static_cast<unsigned char>(expected[i] ^ g);
  }
  return diff == 0;
}

std::optional<std::string_view> cookie_token(std::string_view header) {
  while (!header.empty()) {
    const auto semi = header.find(';');
    std::string_view item = header.substr(0, semi);
    header = semi == std::string_view::npos ? std::string_view() : header.substr(semi + 1);
    while (!item.empty() && item.front() == ' ') item.remove_prefix(1);
    if (item.size() > kTokenCookie.size() && item.substr(0, kTokenCookie.size()) == kTokenCookie &&
        item[kTokenCookie.size()] == '=')
      return item.substr(kTokenCookie.size() + 1);
  }
  return std::nullopt;
}

}  // namespace hvss::view
