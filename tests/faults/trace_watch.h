#pragma once
// Follows a running client's durable servo trace (common/trace/trace_reader.h: it reads what the
// writer thread has flushed, and waits at a torn end) so a fault test can act at the right moment
// -- kill the server while the tool presses, restart it once the force has faded -- and then
// judge the whole run from the same rows.

#include "common/trace/trace_reader.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <thread>

namespace hvss::testing {

class TraceWatch {
 public:
  explicit TraceWatch(std::filesystem::path file) : file_(std::move(file)) {}

  // Polls the file until a row from `from` on satisfies `pred` (the reader's rows, column
  // lookup through col()); returns its index, or nullopt after `timeout` (or when the file is
  // not a trace).
  std::optional<std::size_t> wait_for(std::size_t from,
                                      const std::function<bool(std::span<const double>)>& pred,
                                      std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    std::size_t next = from;
    while (true) {
      if (open()) {
        reader_->read_available();
        for (; next < reader_->rows(); ++next)
          if (pred(reader_->row(next))) return next;
      }
      if (std::chrono::steady_clock::now() > end) return std::nullopt;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }

  // Column index by name (the trace must be open: after a successful wait_for).
  std::size_t col(const std::string& name) const { return reader_->column(name).value(); }
  std::size_t rows() const { return reader_ ? reader_->rows() : 0; }

 private:
  bool open() {
    if (reader_) return true;
    if (!std::filesystem::exists(file_)) return false;
    try {
      reader_.emplace(file_);
      reader_->read_available();
      return reader_->has_header();
    } catch (const trace::TraceError&) {
      reader_.reset();
      return false;
    }
  }

  std::filesystem::path file_;
  std::optional<trace::TraceReader> reader_;
};

}  // namespace hvss::testing
