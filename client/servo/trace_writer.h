#pragma once
// Writes the servo trace from its own thread: the servo tick only pushes a row into a
// preallocated SpscRing (wait-free, dropped and counted when full); this thread drains the ring
// every few milliseconds, formats the rows and, every kFlushPeriod, hands them to the kernel
// (common/trace/trace_output.h). So the servo thread never formats, writes or flushes, and after
// a kill -9 the file holds everything up to the last flush (at most ~100 ms lost).
//
// Format by file name (trace_output.h, docs/RELIABILITY.md): *.csv is CSV text; any other name is
// the durable record format (checksummed records; `hvss-trace check` validates it, `hvss-trace
// csv` exports the same CSV). Columns (SI units):
//   t_s, x_m, y_m, z_m              device time and position
//   command_seq, feedback_seq       this tick's ToolCommand seq; the feedback in use (0: none)
//   feedback_age_ms                 servo clock minus the feedback's receive time (-1: none)
//   response_{x,y,z}_n              unmapped force: local model at x + response-force path
//   mapped_{x,y,z}_n                after the map step, before smoothing
//   device_{x,y,z}_n                written to the device (after smoothing and safety)
//   model_age_ms                    now minus the device time of the command the feedback used
//                                   (round trip + server; -1: none)
//   watchdog_scale                  feedback watchdog force scale (1: off or fresh)
//   energy_j, damping_ns_m          passivity observer energy and controller damping (0: off)
// replay_device.h reads t_s, x_m, y_m, z_m back from either format.

#include "client/servo/servo_loop.h"
#include "common/trace/trace_output.h"

#include <array>
#include <chrono>
#include <cstddef>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

namespace hvss::servo {

inline constexpr std::size_t kTraceColumns = 20;
// The column names, in row order (the CSV header line joined by commas).
const std::vector<std::string>& trace_columns();
// The row's values in column order.
std::array<double, kTraceColumns> trace_values(const TraceRow& row);

class TraceWriter {
 public:
  static constexpr std::chrono::milliseconds kDrainPeriod{5};
  static constexpr std::chrono::milliseconds kFlushPeriod{100};

  // Opens the file (throws std::runtime_error naming it) and starts the writer thread. The ring
  // holds `capacity` rows (default 2 s at 1 kHz, far more than a drain period).
  explicit TraceWriter(const std::filesystem::path& file, std::size_t capacity = 2000);
  ~TraceWriter();  // close()
  TraceWriter(const TraceWriter&) = delete;
  TraceWriter& operator=(const TraceWriter&) = delete;

  concurrency::SpscRing<TraceRow>& ring() noexcept { return ring_; }
  // Stops the thread after draining and flushing every row pushed so far. Idempotent.
  void close();
  // After close(): rows written, and the write error that stopped the writer ("" if none).
  std::size_t rows_written() const noexcept { return written_; }
  const std::string& error() const noexcept { return error_; }

 private:
  void drain();

  trace::TraceOutput out_;
  concurrency::SpscRing<TraceRow> ring_;
  std::size_t written_ = 0;
  std::string error_;  // writer thread until joined
  std::jthread thread_;
};

}  // namespace hvss::servo
