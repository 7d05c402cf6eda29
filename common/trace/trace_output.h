#pragma once
// Where a program's trace rows go, chosen by the file name the user gave (docs/RELIABILITY.md):
//   *.csv      CSV text (csv_rows.h), for humans and spreadsheets; flush() writes it to the file,
//              but a torn last line after a kill -9 is not detected;
//   otherwise  the durable record format (record_framing.h): checksummed records that read back
//              up to the last flush after a kill -9; `hvss-trace csv FILE` turns it into the same
//              CSV text, `hvss-trace check FILE` validates it.
// Both carry the same columns; flush() hands what was appended to the kernel.

#include "common/trace/trace_file_writer.h"

#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <span>

namespace hvss::trace {

// True for a name ending in ".csv" (any case).
bool is_csv_name(const std::filesystem::path& file);

class TraceOutput {
 public:
  // Throws std::runtime_error naming the file when it cannot be written.
  TraceOutput(const std::filesystem::path& file, const TraceSchema& schema);
  ~TraceOutput();
  TraceOutput(const TraceOutput&) = delete;
  TraceOutput& operator=(const TraceOutput&) = delete;

  void append(std::span<const double> row);  // throws std::invalid_argument for a wrong size
  void flush();                              // throws std::runtime_error on a write error
  bool csv() const noexcept { return !records_; }
  std::size_t rows() const noexcept { return rows_; }

 private:
  std::filesystem::path file_;
  std::size_t columns_;
  std::size_t rows_ = 0;
  std::unique_ptr<TraceFileWriter> records_;  // record format
  std::ofstream csv_;                         // CSV
};

}  // namespace hvss::trace
