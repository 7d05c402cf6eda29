#pragma once
// Whitespace tokenizer over an in-memory text that tracks line numbers, so every reader can report
// "file:line: reason" without keeping its own bookkeeping. Internal to hvss_mesh.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace hvss::mesh::detail {

class TextCursor {
 public:
  // first_line lets a reader tokenize a slice of a larger file (a VTU DataArray) with true line
  // numbers. comment, if not '\0', starts a comment that runs to the end of the line (TetGen '#').
  TextCursor(std::string_view text, std::string_view source, int first_line = 1,
             char comment = '\0');

  // Next whitespace-separated token; empty at end of text.
  std::string_view next();
  // Next token without consuming it.
  std::string_view peek();
  // True when only whitespace (and comments) remain.
  bool at_end();
  // True when only whitespace remains before the next newline (or the end of text).
  bool at_line_end() const;
  // Discards the rest of the current line, including its newline.
  void skip_line();
  // The rest of the current line (without the newline), consumed.
  std::string_view take_line();
  // Line of the token returned last (or of the current position before any token).
  int line() const { return token_line_; }
  std::size_t remaining_bytes() const { return text_.size() - pos_; }
  std::string_view source() const { return source_; }

  std::int64_t integer(std::string_view what);
  double real(std::string_view what);
  // A finite real: NaN and Inf coordinates are rejected here, where the line is known.
  double coordinate(std::string_view what);
  // A non-negative element count from a header; rejects counts an Index cannot hold.
  std::int64_t count(std::string_view what);
  // Consumes the next token and fails unless it equals keyword.
  void expect(std::string_view keyword);

  [[noreturn]] void fail(std::string_view message) const;
  [[noreturn]] void fail_at(int line, std::string_view message) const;

 private:
  void skip_space();
  std::string_view need(std::string_view what);

  std::string_view text_;
  std::string_view source_;
  std::size_t pos_ = 0;
  int line_ = 1;
  int token_line_ = 1;
  // End-of-file errors point at the last line that had content, not the empty one after it.
  int content_line_ = 1;
  char comment_;
};

// Parses a whole token as a number; false on junk, empty or out of range.
bool parse_int(std::string_view token, std::int64_t& out);
bool parse_real(std::string_view token, double& out);

// Upper bound for reserve(): a header may declare any count, but each item needs at least
// min_bytes of text, so the file size bounds what is really there. Stops a 20-byte file that
// declares 2^31 nodes from allocating gigabytes before it is found truncated.
inline std::size_t capped_reserve(std::int64_t declared, std::size_t bytes_left,
                                  std::size_t min_bytes) {
  const std::size_t cap = bytes_left / min_bytes + 1;
  return declared < 0 ? 0 : std::min(static_cast<std::size_t>(declared), cap);
}

}  // namespace hvss::mesh::detail
