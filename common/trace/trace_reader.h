#pragma once
// Reads durable trace files (record_framing.h) record by record and says exactly where a file is
// damaged. Incremental: read_available() picks up what a live writer has flushed since the last
// call (a test watching a running client, a "tail -f"), and a torn last record is kept pending,
// not reported as damage, until the caller decides the writer is gone (finish()).
//
// Damage stops reading: the rows before it are kept and returned, nothing after it is trusted.

#include "common/trace/trace_file_writer.h"

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace hvss::trace {

// The file is not a trace at all (cannot be opened, wrong magic, no valid header): the message
// names the file, and the byte offset where that was found.
class TraceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct TraceDamage {
  std::size_t record = 0;    // index of the first bad record (0 = the header)
  std::uint64_t offset = 0;  // its first byte in the file
  std::string reason;        // what is wrong with it
};

class TraceReader {
 public:
  // Opens the file; throws TraceError when it cannot be opened.
  explicit TraceReader(const std::filesystem::path& file);

  // Reads every complete record appended since the last call and returns the number of rows it
  // added. Throws TraceError when the magic or the header is wrong (once they are complete).
  std::size_t read_available();
  // The writer is gone: a pending torn record becomes damage ("truncated"). Idempotent.
  void finish();

  bool has_header() const noexcept { return has_header_; }
  const TraceSchema& schema() const noexcept { return schema_; }
  std::size_t columns() const noexcept { return schema_.columns.size(); }
  std::size_t rows() const noexcept { return columns() == 0 ? 0 : values_.size() / columns(); }
  std::span<const double> row(std::size_t i) const noexcept {
    return {values_.data() + i * columns(), columns()};
  }
  const std::vector<double>& values() const noexcept { return values_; }  // row-major
  // Index of the column named `name`, or nullopt.
  std::optional<std::size_t> column(std::string_view name) const noexcept;

  const std::optional<TraceDamage>& damage() const noexcept { return damage_; }
  std::uint64_t valid_bytes() const noexcept { return offset_; }  // end of the last good record
  std::size_t pending_bytes() const noexcept { return pending_.size(); }
  std::size_t records() const noexcept { return records_; }  // good records, header included

 private:
  void parse_pending();

  std::filesystem::path file_;
  std::ifstream in_;
  std::string pending_;  // bytes read but not yet a complete record
  std::uint64_t offset_ = 0;
  bool has_magic_ = false, has_header_ = false, finished_ = false;
  std::size_t records_ = 0;
  TraceSchema schema_;
  std::vector<double> values_;
  std::optional<TraceDamage> damage_;
};

// Everything in a finished file (read_available + finish). Throws TraceError as above.
TraceReader read_trace(const std::filesystem::path& file);

// True when the file starts with the trace magic (cheap sniffing for readers of both formats).
bool is_trace_file(const std::filesystem::path& file);

}  // namespace hvss::trace
