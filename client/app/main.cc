// hvss-client: the client's 1 kHz servo loop on a haptic device.
//   --device sim|replay|openhaptics   back-end (sim: a simulated PHANToM Desktop held by a
//                                     simulated hand following a built-in press-and-stroke path)
//   --local-model none|floor          what is rendered while there is no server
// Networking (DDS) arrives with the transport glue (issue #4, next step): for now the loop runs
// with NO server and says so at start.

#include "client/device/make_device.h"
#include "client/device/replay_device.h"
#include "client/render/local_contact_model.h"
#include "client/servo/servo_loop.h"
#include "client/servo/trace_writer.h"
#include "common/cli/command_line.h"

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <memory>
#include <optional>

namespace {

// Floor of the built-in local model: the plane y = -20 mm (device frame, y up), K = 1.5 N/mm,
// inside the PHANToM Desktop's rated stiffness on every axis (1.48 N/mm is z; this is y: 2.35).
constexpr double kFloorY = -0.020;
constexpr double kFloorStiffness = 1500.0;

// Minimum-jerk blend 0 -> 1 over s in [0, 1].
double min_jerk(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * s * (10 - 15 * s + 6 * s * s);
}

// A 5 s press-and-stroke path, repeated: down 30 mm (10 mm below the floor), stroke 20 mm in x
// and back, up again, rest.
Eigen::Vector3d press_and_stroke(double t) {
  const double u = std::fmod(t, 5.0);
  const double down = min_jerk(u / 1.0) - min_jerk((u - 3.5) / 1.0);
  const double stroke = min_jerk((u - 1.25) / 1.0) - min_jerk((u - 2.25) / 1.0);
  return {0.020 * stroke, -0.030 * down, 0.0};
}

void write_json(const std::string& file, const nlohmann::json& j) {
  std::ofstream out(file);
  if (!out) throw std::runtime_error(file + ": cannot write");
  out << j.dump(2) << '\n';
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "hvss-client: the 1 kHz haptic servo loop (device, local model, map, smooth, safety)",
      "hvss-client"};
  std::string device_name = "sim", trace_file, summary_file, replay_file, log_level = "info";
  std::string local_model = "none";
  double duration = 5.0;
  bool virtual_clock = false, no_map = false;
  app.add_option("--device", device_name, "Device back-end")
      ->check(CLI::IsMember(hvss::device::device_names()))
      ->capture_default_str();
  app.add_option("--duration", duration, "Run time, s")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--replay-file", replay_file, "Trace CSV for --device replay");
  app.add_option("--local-model", local_model,
                 "Local contact model with no server: none, or floor (plane y = -20 mm, 1.5 N/mm)")
      ->check(CLI::IsMember({"none", "floor"}))
      ->capture_default_str();
  app.add_flag("--no-map", no_map, "Send forces unscaled (skip the map step, Eq. 1)");
  app.add_flag("--virtual-clock", virtual_clock,
               "Step deterministically with no sleeping (as fast as the CPU goes)");
  app.add_option("--trace", trace_file, "Write one CSV row per servo tick");
  app.add_option("--summary-json", summary_file, "Write a JSON summary of the run");
  hvss::cli::add_log_level(app, log_level);
  if (auto code = hvss::cli::parse(app, argc, argv, log_level)) return *code;

  try {
    hvss::servo::ServoConfig config;
    config.map_enabled = !no_map;
    hvss::device::DeviceOptions device_options;
    device_options.servo_period = 1.0 / config.rate_hz;
    device_options.target = press_and_stroke;
    device_options.replay_file = replay_file;
    auto device = hvss::device::make_device(device_name, device_options);

    spdlog::warn(
        "no server: networking arrives with the transport glue (issue #4, next step); the loop "
        "runs "
        "locally with local model '{}'{}",
        local_model,
        local_model == "floor" ? " (plane y = -20 mm, normal +y, K = 1.5 N/mm)" : " (no force)");
    spdlog::info("device {}: {} s at {} Hz, {} clock, map {}", device->name(), duration,
                 config.rate_hz, virtual_clock ? "virtual" : "real-time (clock_nanosleep)",
                 no_map ? "off" : "on");

    hvss::servo::ServoLoop loop(*device, config);
    if (local_model == "floor") {
      hvss::servo::Feedback fb;
      fb.seq = 1;
      fb.receive_time_ns = virtual_clock ? 0 : hvss::servo::monotonic_ns();
      fb.model = hvss::render::plane_model({0, kFloorY, 0}, {0, 1, 0}, kFloorStiffness);
      loop.feedback_input().publish(fb);
    }

    const auto planned = static_cast<std::size_t>(std::llround(duration * config.rate_hz));
    std::optional<hvss::servo::TraceWriter> trace;
    if (!trace_file.empty())
      // A virtual clock runs far faster than the writer drains: hold every row then.
      trace.emplace(trace_file, virtual_clock ? planned + 1 : std::size_t{2000});

    hvss::servo::RunOptions run_options;
    run_options.duration_s = duration;
    run_options.virtual_clock = virtual_clock;
    run_options.trace = trace ? &trace->ring() : nullptr;
    const auto s = hvss::servo::run(loop, run_options);
    trace.reset();  // drain and close before reporting

    spdlog::info(
        "{} ticks, {} overruns, tick work median {:.1f} us p99 {:.1f} us max {:.1f} us, lateness "
        "median {:.1f} us p99 {:.1f} us, peak device force {:.3f} N, dropped trace rows {}",
        s.ticks, s.overruns, s.tick_work_us_median, s.tick_work_us_p99, s.tick_work_us_max,
        s.lateness_us_median, s.lateness_us_p99, s.peak_device_force_n, s.dropped_trace_rows);
    if (!summary_file.empty()) {
      write_json(summary_file, {{"device", std::string(device->name())},
                                {"local_model", local_model},
                                {"server", nullptr},
                                {"virtual_clock", virtual_clock},
                                {"ticks", s.ticks},
                                {"overruns", s.overruns},
                                {"tick_work_us",
                                 {{"median", s.tick_work_us_median},
                                  {"p99", s.tick_work_us_p99},
                                  {"max", s.tick_work_us_max}}},
                                {"lateness_us",
                                 {{"median", s.lateness_us_median},
                                  {"p99", s.lateness_us_p99},
                                  {"max", s.lateness_us_max}}},
                                {"peak_device_force_n", s.peak_device_force_n},
                                {"variance", {s.variance.x(), s.variance.y(), s.variance.z()}},
                                {"dropped_trace_rows", s.dropped_trace_rows},
                                {"rejected_feedback", loop.rejected_feedback()}});
    }
    return 0;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}
