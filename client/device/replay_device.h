#pragma once
// Plays a recorded device trace back through the servo loop, for reproducing a session offline:
// read() returns the recorded position at the replay clock (linear interpolation between rows;
// the velocity is the slope of the current segment), write() records the force the loop sends.
// The replay clock advances by one servo period per write(), like the simulated device, so a trace
// recorded at the servo rate is read back row by row, exactly. After the last row the position
// holds and finished() is true.
//
// Trace file, either format of client/servo/trace_writer.h:
//  * durable records (common/trace, recognised by their magic): the columns named "t_s", "x_m",
//    "y_m", "z_m" or "t", "x", "y", "z"; the rows before any damage are replayed (a session
//    killed mid-write replays up to its last flush);
//  * CSV: a header line naming the columns is looked up for the same names; without a header the
//    first four columns are t, x, y, z. '#' lines and blank lines are skipped.
// Units s and m.

#include "client/device/haptic_device.h"

#include <cstddef>
#include <filesystem>
#include <vector>

namespace hvss::device {

struct ReplayTrace {
  std::vector<double> time;               // s, strictly increasing
  std::vector<Eigen::Vector3d> position;  // m
};

// Throws std::runtime_error naming the file and line for unreadable or malformed input.
ReplayTrace load_replay_trace(const std::filesystem::path& file);

struct RecordedForce {
  double time = 0;  // replay clock, s
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
};

class ReplayDevice final : public HapticDevice {
 public:
  // Throws std::invalid_argument for an empty trace, non-increasing times or period <= 0.
  // Storage for one recorded force per row (plus `extra_writes`) is reserved here; writes beyond
  // it are counted in dropped_writes(), never allocated in the loop.
  ReplayDevice(ReplayTrace trace, double servo_period, std::size_t extra_writes = 1000,
               DeviceLimits limits = phantom_desktop_limits());

  DeviceState read() noexcept override;
  void write(const Eigen::Vector3d& force) noexcept override;
  DeviceLimits limits() const override { return limits_; }
  std::string_view name() const override { return "replay"; }

  bool finished() const noexcept;
  const std::vector<RecordedForce>& recorded_forces() const noexcept { return forces_; }
  std::size_t dropped_writes() const noexcept { return dropped_; }
  const ReplayTrace& trace() const noexcept { return trace_; }

 private:
  ReplayTrace trace_;
  double period_;
  DeviceLimits limits_;
  std::size_t ticks_ = 0;
  std::size_t cursor_ = 0;  // row at or before the replay clock
  std::vector<RecordedForce> forces_;
  std::size_t dropped_ = 0;
};

}  // namespace hvss::device
