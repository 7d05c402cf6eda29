#pragma once
// Writes a durable trace file (record_framing.h): the header record, then one record per row.
// Rows are framed into a memory buffer; flush() hands the buffer to the kernel with write(2), so
// whatever was flushed survives a kill -9 of the process (not a power cut: no fsync, which would
// cost milliseconds on the writer thread for a failure mode the traces do not need to cover).
// Callers flush periodically (the servo trace every 100 ms of wall time from its writer thread,
// the offline server trace every 100 ms of simulated time); the destructor flushes the rest.
//
// Not thread-safe: one thread appends and flushes (never the servo thread, trace_writer.h).

#include <cstddef>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace hvss::v1 {
class TraceRecord;
}

namespace hvss::trace {

struct TraceSchema {
  std::string kind;                  // "client_servo", "server_offline"
  std::vector<std::string> columns;  // names with units
  std::string producer;              // program name
};

class TraceFileWriter {
 public:
  // Creates (truncates) the file and writes the magic and the header at once. Throws
  // std::runtime_error naming the file when it cannot, and std::invalid_argument for a schema
  // without columns.
  TraceFileWriter(const std::filesystem::path& file, const TraceSchema& schema);
  ~TraceFileWriter();  // flushes; errors there are swallowed (see flush() for checked flushing)
  TraceFileWriter(const TraceFileWriter&) = delete;
  TraceFileWriter& operator=(const TraceFileWriter&) = delete;

  // One row; throws std::invalid_argument unless it has one value per column.
  void append(std::span<const double> row);
  // Writes the buffered records to the file. Throws std::runtime_error on a write error.
  void flush();

  std::size_t columns() const noexcept { return columns_; }
  std::size_t rows() const noexcept { return rows_; }
  std::size_t buffered_bytes() const noexcept { return buffer_.size(); }

 private:
  std::filesystem::path file_;
  int fd_ = -1;
  std::size_t columns_ = 0;
  std::size_t rows_ = 0;
  std::string buffer_;                       // framed records not yet written
  std::unique_ptr<v1::TraceRecord> record_;  // reused for every row
  std::string payload_;                      // reused serialization buffer
};

}  // namespace hvss::trace
