#include "common/mesh/text_cursor.h"

#include "common/mesh/mesh_error.h"
#include "common/mesh/tet_mesh.h"

#include <charconv>
#include <cmath>
#include <limits>

namespace hvss::mesh::detail {
namespace {

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v';
}

std::string quoted(std::string_view token) {
  // Long junk (e.g. a binary blob) would make the message unreadable.
  constexpr std::size_t kMax = 40;
  std::string s = "'";
  s += token.substr(0, kMax);
  if (token.size() > kMax) s += "...";
  s += "'";
  return s;
}

}  // namespace

bool parse_int(std::string_view token, std::int64_t& out) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  const char* end = token.data() + token.size();
  auto [p, ec] = std::from_chars(token.data(), end, out);
  return ec == std::errc() && p == end && !token.empty();
}

bool parse_real(std::string_view token, double& out) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  const char* end = token.data() + token.size();
  auto [p, ec] = std::from_chars(token.data(), end, out);
  return ec == std::errc() && p == end && !token.empty();
}

TextCursor::TextCursor(std::string_view text, std::string_view source, int first_line, char comment)
    : text_(text),
      source_(source),
      line_(first_line),
      token_line_(first_line),
      content_line_(first_line),
      comment_(comment) {}

void TextCursor::skip_space() {
  while (pos_ < text_.size()) {
    const char c = text_[pos_];
    if (c == '\n') {
      ++line_;
      ++pos_;
    } else if (is_space(c)) {
      ++pos_;
    } else if (comment_ != '\0' && c == comment_) {
      while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
    } else {
      break;
    }
  }
}

std::string_view TextCursor::next() {
  skip_space();
  token_line_ = line_;
  const std::size_t start = pos_;
  while (pos_ < text_.size() && !is_space(text_[pos_]) &&
         !(comment_ != '\0' && text_[pos_] == comment_)) {
    ++pos_;
  }
  if (pos_ > start) content_line_ = token_line_;
  return text_.substr(start, pos_ - start);
}

std::string_view TextCursor::peek() {
  const std::size_t pos = pos_;
  const int line = line_;
  const int token_line = token_line_;
  const int content_line = content_line_;
  const std::string_view token = next();
  pos_ = pos;
  line_ = line;
  token_line_ = token_line;
  content_line_ = content_line;
  return token;
}

bool TextCursor::at_end() {
  skip_space();
  return pos_ >= text_.size();
}

bool TextCursor::at_line_end() const {
  for (std::size_t p = pos_; p < text_.size(); ++p) {
    const char c = text_[p];
    if (c == '\n' || (comment_ != '\0' && c == comment_)) return true;
    if (!is_space(c)) return false;
  }
  return true;
}

void TextCursor::skip_line() { (void)take_line(); }

std::string_view TextCursor::take_line() {
  const std::size_t start = pos_;
  while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
  std::string_view line = text_.substr(start, pos_ - start);
  if (pos_ < text_.size()) {
    ++pos_;
    ++line_;
  }
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  return line;
}

std::string_view TextCursor::need(std::string_view what) {
  const std::string_view token = next();
  if (token.empty()) {
    fail_at(content_line_,
            "unexpected end of file while reading " + std::string(what) + " (truncated file?)");
  }
  return token;
}

std::int64_t TextCursor::integer(std::string_view what) {
  const std::string_view token = need(what);
  std::int64_t value = 0;
  if (!parse_int(token, value)) {
    fail("bad number " + quoted(token) + " for " + std::string(what) + " (expected an integer)");
  }
  return value;
}

double TextCursor::real(std::string_view what) {
  const std::string_view token = need(what);
  double value = 0;
  if (!parse_real(token, value)) {
    fail("bad number " + quoted(token) + " for " + std::string(what));
  }
  return value;
}

double TextCursor::coordinate(std::string_view what) {
  const double value = real(what);
  if (!std::isfinite(value)) fail("NaN/Inf coordinate in " + std::string(what));
  return value;
}

std::int64_t TextCursor::count(std::string_view what) {
  const std::int64_t value = integer(what);
  if (value < 0) fail("negative count " + std::to_string(value) + " for " + std::string(what));
  if (value > std::numeric_limits<Index>::max()) {
    fail("declared count " + std::to_string(value) + " for " + std::string(what) +
         " is larger than this loader supports");
  }
  return value;
}

void TextCursor::expect(std::string_view keyword) {
  const std::string_view token = next();
  if (token != keyword) {
    if (token.empty()) {
      fail_at(content_line_,
              "unexpected end of file, expected " + std::string(keyword) + " (truncated file?)");
    }
    fail("expected " + std::string(keyword) + ", found " + quoted(token));
  }
}

void TextCursor::fail(std::string_view message) const { fail_at(token_line_, message); }

void TextCursor::fail_at(int line, std::string_view message) const {
  throw MeshError(std::string(source_) + ":" + std::to_string(line) + ": " + std::string(message));
}

}  // namespace hvss::mesh::detail
