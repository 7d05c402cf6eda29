#pragma once
// Scripted tool paths for offline runs and the simulated hand: piecewise minimum-jerk motion
// through timed waypoints, so velocity and acceleration are continuous at every waypoint. Below
// both client and server (the client's hand and the server's offline run follow the same path).

#include <Eigen/Core>

#include <filesystem>
#include <string>
#include <vector>

namespace hvss::scene {

struct Waypoint {
  double time = 0;                    // s
  Eigen::Vector3d position{0, 0, 0};  // m
};

class Trajectory {
 public:
  // Waypoints must have strictly increasing times; throws std::invalid_argument otherwise.
  explicit Trajectory(std::vector<Waypoint> waypoints);

  Eigen::Vector3d position(double t) const;  // clamps to the first/last waypoint
  double duration() const { return waypoints_.back().time; }
  const std::vector<Waypoint>& waypoints() const { return waypoints_; }

 private:
  std::vector<Waypoint> waypoints_;
};

// The built-in press_tumour path (5 s): approach from `start` to touch `top` (the highest point of
// the tumour) from above, press 5 mm in, stroke sideways (+x) by kStrokeLength — short enough to
// stay on the paper-sized tumour (r = 9 mm) — withdraw to the start height, hold.
inline constexpr double kStrokeLength = 0.006;
Trajectory press_tumour(const Eigen::Vector3d& start, const Eigen::Vector3d& top,
                        double tool_radius);

// The path made into a loop for repeated runs (soak tests, fault tests that need a second press):
// after its last waypoint the tool goes back to the first one in `return_s` (minimum jerk, like
// every segment, so velocity stays continuous), and repeat_position() plays it over and over.
// Throws std::invalid_argument for a return time that is not finite and > 0.
Trajectory closed_loop(const Trajectory& path, double return_s);
// position(t mod duration) of a closed loop, t >= 0.
Eigen::Vector3d repeat_position(const Trajectory& loop, double t);

// A path file: CSV "t,x,y,z" in s and m, header line optional, '#' comments. Throws
// std::runtime_error naming the file, line and what is wrong.
Trajectory load_trajectory(const std::filesystem::path& file);

}  // namespace hvss::scene
