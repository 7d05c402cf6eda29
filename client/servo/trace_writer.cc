#include "client/servo/trace_writer.h"

#include <array>
#include <charconv>
#include <chrono>
#include <ostream>
#include <stdexcept>

namespace hvss::servo {

namespace {

// Shortest text that reads back as the same double (the replay device reads positions back).
void put(std::ostream& out, double v) {
  std::array<char, 32> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  out.write(buf.data(), r.ptr - buf.data());
}

}  // namespace

void write_trace_row(std::ostream& out, const TraceRow& r) {
  put(out, r.time);
  for (double p : r.position) out << ',', put(out, p);
  out << ',' << r.command_seq << ',' << r.feedback_seq << ',';
  put(out, r.feedback_age_ms);
  for (const auto* v : {&r.response, &r.mapped, &r.device})
    for (double f : *v) out << ',', put(out, f);
  for (double x : {r.model_age_ms, r.watchdog_scale, r.energy_j, r.damping_ns_m})
    out << ',', put(out, x);
  out << '\n';
}

TraceWriter::TraceWriter(const std::filesystem::path& file, std::size_t capacity)
    : out_(file), ring_(capacity) {
  if (!out_) throw std::runtime_error(file.string() + ": cannot write trace");
  out_ << kTraceHeader << '\n';
  thread_ = std::jthread([this](std::stop_token stop) {
    while (!stop.stop_requested()) {
      drain();
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    drain();  // rows pushed before the stop request
  });
}

TraceWriter::~TraceWriter() {
  thread_.request_stop();
  thread_.join();
  out_.flush();
}

void TraceWriter::drain() {
  TraceRow row;
  while (ring_.try_pop(row)) {
    write_trace_row(out_, row);
    ++written_;
  }
}

}  // namespace hvss::servo
