#include "client/device/replay_device.h"

#include "common/trace/trace_reader.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <stdexcept>
#include <string>
#include <string_view>

namespace hvss::device {
namespace {

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    auto field = line.substr(start, comma == std::string_view::npos ? line.npos : comma - start);
    while (!field.empty() && (field.front() == ' ' || field.front() == '\t'))
      field.remove_prefix(1);
    while (!field.empty() && (field.back() == ' ' || field.back() == '\t' || field.back() == '\r'))
      field.remove_suffix(1);
    out.push_back(field);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

// The time and position columns by name: "t_s", "x_m", "y_m", "z_m" (the servo trace) or "t",
// "x", "y", "z". `what` names the file (and line) in the error.
template <typename Names>
std::array<std::size_t, 4> find_columns(const Names& names, const std::string& what) {
  constexpr std::array<std::array<std::string_view, 2>, 4> wanted{
      {{"t_s", "t"}, {"x_m", "x"}, {"y_m", "y"}, {"z_m", "z"}}};
  std::array<std::size_t, 4> col{};
  for (std::size_t k = 0; k < 4; ++k) {
    std::size_t i = 0;
    for (; i < names.size(); ++i)
      if (names[i] == wanted[k][0] || names[i] == wanted[k][1]) break;
    if (i == names.size())
      throw std::runtime_error(what + ": header has no column '" + std::string(wanted[k][0]) +
                               "' or '" + std::string(wanted[k][1]) + "'");
    col[k] = i;
  }
  return col;
}

// Appends one row, checking what the CSV rows are checked for.
void add_row(ReplayTrace& trace, const std::array<double, 4>& v, const std::string& what) {
  for (double x : v)
    if (!std::isfinite(x)) throw std::runtime_error(what + ": expected finite numbers t, x, y, z");
  if (!trace.time.empty() && !(v[0] > trace.time.back()))
    throw std::runtime_error(what + ": time must increase strictly");
  trace.time.push_back(v[0]);
  trace.position.emplace_back(v[1], v[2], v[3]);
}

// A durable trace (common/trace): the rows before any damage -- a session killed mid-write
// replays up to its last flush.
ReplayTrace load_record_trace(const std::filesystem::path& file) {
  const auto r = trace::read_trace(file);
  const auto col = find_columns(r.schema().columns, file.string());
  ReplayTrace trace;
  for (std::size_t i = 0; i < r.rows(); ++i) {
    const auto row = r.row(i);
    add_row(trace, {row[col[0]], row[col[1]], row[col[2]], row[col[3]]},
            file.string() + ": row " + std::to_string(i));
  }
  if (trace.time.empty()) throw std::runtime_error(file.string() + ": replay trace has no rows");
  return trace;
}

bool parse_double(std::string_view s, double& out) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc{} && r.ptr == s.data() + s.size();
}

}  // namespace

ReplayTrace load_replay_trace(const std::filesystem::path& file) {
  if (trace::is_trace_file(file)) return load_record_trace(file);
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ": cannot open replay trace");
  ReplayTrace trace;
  std::array<std::size_t, 4> col{0, 1, 2, 3};
  bool first = true;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.empty() || line[0] == '#' || line.find_first_not_of(" \t\r") == line.npos) continue;
    const auto fields = split(line);
    const std::string where = file.string() + ":" + std::to_string(number);
    double probe;
    if (first && !fields.empty() && !parse_double(fields[0], probe)) {
      col = find_columns(fields, where);  // a header line
      first = false;
      continue;
    }
    first = false;
    std::array<double, 4> v{};
    for (std::size_t k = 0; k < 4; ++k) {
      if (col[k] >= fields.size() || !parse_double(fields[col[k]], v[k]))
        throw std::runtime_error(where + ": expected finite numbers t, x, y, z");
    }
    add_row(trace, v, where);
  }
  if (trace.time.empty()) throw std::runtime_error(file.string() + ": replay trace has no rows");
  return trace;
}

ReplayDevice::ReplayDevice(ReplayTrace trace, double servo_period, std::size_t extra_writes,
                           DeviceLimits limits)
    : trace_(std::move(trace)), period_(servo_period), limits_(limits) {
  if (trace_.time.empty() || trace_.time.size() != trace_.position.size())
    throw std::invalid_argument("ReplayDevice: empty trace");
  for (std::size_t i = 1; i < trace_.time.size(); ++i)
    if (!(trace_.time[i] > trace_.time[i - 1]))
      throw std::invalid_argument("ReplayDevice: trace times must increase strictly");
  if (!(servo_period > 0)) throw std::invalid_argument("ReplayDevice: servo period must be > 0");
  forces_.reserve(trace_.time.size() + extra_writes);
}

DeviceState ReplayDevice::read() noexcept {
  const auto& t = trace_.time;
  const auto& p = trace_.position;
  // Replay clock from the first row; a tolerance of 1e-6 periods absorbs the rounding of times
  // written as decimal text, so a trace recorded at this period is read back row by row.
  const double now = t.front() + static_cast<double>(ticks_) * period_;
  const double tolerance = 1e-6 * period_;
  while (cursor_ + 1 < t.size() && t[cursor_ + 1] <= now + tolerance) ++cursor_;
  DeviceState s;
  s.time = now - t.front();
  if (cursor_ + 1 >= t.size()) {
    s.position = p.back();
  } else {
    const double span = t[cursor_ + 1] - t[cursor_];
    const double a = std::clamp((now - t[cursor_]) / span, 0.0, 1.0);
    s.position = a < tolerance / span ? p[cursor_] : (1 - a) * p[cursor_] + a * p[cursor_ + 1];
    s.velocity = (p[cursor_ + 1] - p[cursor_]) / span;
  }
  return s;
}

void ReplayDevice::write(const Eigen::Vector3d& force) noexcept {
  const double now = static_cast<double>(ticks_) * period_;
  if (forces_.size() < forces_.capacity())
    forces_.push_back({now, force});
  else
    ++dropped_;
  ++ticks_;
}

bool ReplayDevice::finished() const noexcept {
  return trace_.time.front() + static_cast<double>(ticks_) * period_ >=
         trace_.time.back() - 1e-6 * period_;
}

}  // namespace hvss::device
