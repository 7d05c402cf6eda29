#pragma once
// Writes the servo trace to a CSV file from its own thread: the servo tick only pushes a row into
// a preallocated SpscRing (wait-free, dropped and counted when full); this thread drains the ring
// every few milliseconds and does the formatting and file I/O, which may block.
//
// Columns (SI units):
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
// replay_device.h reads t_s, x_m, y_m, z_m back.

#include "client/servo/servo_loop.h"

#include <cstddef>
#include <filesystem>
#include <fstream>
#include <iosfwd>
#include <thread>

namespace hvss::servo {

inline constexpr const char* kTraceHeader =
    "t_s,x_m,y_m,z_m,command_seq,feedback_seq,feedback_age_ms,response_x_n,response_y_n,"
    "response_z_n,mapped_x_n,mapped_y_n,mapped_z_n,device_x_n,device_y_n,device_z_n,model_age_ms,"
    "watchdog_scale,energy_j,damping_ns_m";

void write_trace_row(std::ostream& out, const TraceRow& row);

class TraceWriter {
 public:
  // Opens the file (throws std::runtime_error naming it) and starts the writer thread. The ring
  // holds `capacity` rows (default 2 s at 1 kHz, far more than a drain period).
  explicit TraceWriter(const std::filesystem::path& file, std::size_t capacity = 2000);
  // Stops the thread after draining every row pushed so far, then closes the file.
  ~TraceWriter();
  TraceWriter(const TraceWriter&) = delete;
  TraceWriter& operator=(const TraceWriter&) = delete;

  concurrency::SpscRing<TraceRow>& ring() noexcept { return ring_; }
  std::size_t rows_written() const noexcept { return written_; }  // after the destructor's drain

 private:
  void drain();

  std::ofstream out_;
  concurrency::SpscRing<TraceRow> ring_;
  std::size_t written_ = 0;
  std::jthread thread_;
};

}  // namespace hvss::servo
