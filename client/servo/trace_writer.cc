#include "client/servo/trace_writer.h"

#include <exception>

namespace hvss::servo {

const std::vector<std::string>& trace_columns() {
  static const std::vector<std::string> columns{"t_s",
                                                "x_m",
                                                "y_m",
                                                "z_m",
                                                "command_seq",
                                                "feedback_seq",
                                                "feedback_age_ms",
                                                "response_x_n",
                                                "response_y_n",
                                                "response_z_n",
                                                "mapped_x_n",
                                                "mapped_y_n",
                                                "mapped_z_n",
                                                "device_x_n",
                                                "device_y_n",
                                                "device_z_n",
                                                "model_age_ms",
                                                "watchdog_scale",
                                                "energy_j",
                                                "damping_ns_m"};
  return columns;
}

std::array<double, kTraceColumns> trace_values(const TraceRow& r) {
  return {r.time,
          r.position[0],
          r.position[1],
          r.position[2],
          static_cast<double>(r.command_seq),
          static_cast<double>(r.feedback_seq),
          r.feedback_age_ms,
          r.response[0],
          r.response[1],
          r.response[2],
          r.mapped[0],
          r.mapped[1],
          r.mapped[2],
          r.device[0],
          r.device[1],
          r.device[2],
          r.model_age_ms,
          r.watchdog_scale,
          r.energy_j,
          r.damping_ns_m};
}

TraceWriter::TraceWriter(const std::filesystem::path& file, std::size_t capacity)
    : out_(file, {"client_servo", trace_columns(), "hvss-client"}), ring_(capacity) {
  thread_ = std::jthread([this](std::stop_token stop) {
    try {
      auto next_flush = std::chrono::steady_clock::now() + kFlushPeriod;
      while (!stop.stop_requested()) {
        drain();
        if (std::chrono::steady_clock::now() >= next_flush) {
          out_.flush();
          next_flush += kFlushPeriod;
        }
        std::this_thread::sleep_for(kDrainPeriod);
      }
      drain();  // rows pushed before the stop request
      out_.flush();
    } catch (const std::exception& e) {
      // A full disk or a vanished file: stop writing; the servo loop goes on (its pushes are
      // then counted as dropped once the ring is full), and the owner reports error().
      error_ = e.what();
    }
  });
}

TraceWriter::~TraceWriter() { close(); }

void TraceWriter::close() {
  if (!thread_.joinable()) return;
  thread_.request_stop();
  thread_.join();
}

void TraceWriter::drain() {
  TraceRow row;
  while (ring_.try_pop(row)) {
    const auto values = trace_values(row);
    out_.append(values);
    ++written_;
  }
}

}  // namespace hvss::servo
