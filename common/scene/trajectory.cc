#include "common/scene/trajectory.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

namespace hvss::scene {
namespace {

// "t,x,y,z" with strtod, which (unlike iostreams) reads nan and inf so they can be rejected by
// name rather than as a syntax error.
bool parse_row(const std::string& line, Waypoint& w) {
  double v[4];
  const char* p = line.c_str();
  for (int i = 0; i < 4; ++i) {
    char* end = nullptr;
    v[i] = std::strtod(p, &end);
    if (end == p) return false;
    p = end;
    while (*p == ' ' || *p == '\t') ++p;
    if (i < 3) {
      if (*p != ',') return false;
      ++p;
    }
  }
  while (*p == ' ' || *p == '\t' || *p == '\r') ++p;
  if (*p != '\0') return false;
  w.time = v[0];
  w.position = {v[1], v[2], v[3]};
  return true;
}

}  // namespace

Trajectory::Trajectory(std::vector<Waypoint> waypoints) : waypoints_(std::move(waypoints)) {
  if (waypoints_.empty()) throw std::invalid_argument("a trajectory needs at least one waypoint");
  for (std::size_t i = 1; i < waypoints_.size(); ++i) {
    if (!(waypoints_[i].time > waypoints_[i - 1].time)) {
      throw std::invalid_argument("waypoint " + std::to_string(i) + ": times must increase");
    }
  }
}

Eigen::Vector3d Trajectory::position(double t) const {
  if (t <= waypoints_.front().time) return waypoints_.front().position;
  if (t >= waypoints_.back().time) return waypoints_.back().position;
  const auto next = std::upper_bound(waypoints_.begin(), waypoints_.end(), t,
                                     [](double v, const Waypoint& w) { return v < w.time; });
  const auto& b = *next;
  const auto& a = *(next - 1);
  // Minimum-jerk blend s(u) = 10u^3 - 15u^4 + 6u^5 (Flash & Hogan 1985): rest to rest.
  const double u = (t - a.time) / (b.time - a.time);
  const double s = u * u * u * (10 - 15 * u + 6 * u * u);
  return a.position + s * (b.position - a.position);
}

Trajectory press_tumour(const Eigen::Vector3d& start, const Eigen::Vector3d& top,
                        double tool_radius) {
  const Eigen::Vector3d above{top.x(), top.y(), start.z()};
  const Eigen::Vector3d touch = top + Eigen::Vector3d(0, 0, tool_radius);
  const Eigen::Vector3d pressed = touch - Eigen::Vector3d(0, 0, 0.005);
  const Eigen::Vector3d stroked = pressed + Eigen::Vector3d(kStrokeLength, 0, 0);
  const Eigen::Vector3d lifted{stroked.x(), stroked.y(), start.z()};
  return Trajectory({{0.0, start},
                     {0.5, above},
                     {1.5, touch},
                     {2.3, pressed},
                     {3.5, stroked},
                     {4.5, lifted},
                     {5.0, lifted}});
}

Trajectory closed_loop(const Trajectory& path, double return_s) {
  if (!std::isfinite(return_s) || return_s <= 0)
    throw std::invalid_argument("closed_loop: the return time must be finite and > 0");
  auto points = path.waypoints();
  points.push_back({path.duration() + return_s, points.front().position});
  return Trajectory(std::move(points));
}

Eigen::Vector3d repeat_position(const Trajectory& loop, double t) {
  const double start = loop.waypoints().front().time;
  const double period = loop.duration() - start;
  if (!(period > 0) || t <= start) return loop.position(t);
  return loop.position(start + std::fmod(t - start, period));
}

Trajectory load_trajectory(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ": cannot open trajectory file");
  std::vector<Waypoint> points;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const auto where = [&] { return file.string() + ":" + std::to_string(number) + ": "; };
    if (line.empty() || line[0] == '#') continue;
    if (line.rfind("t,", 0) == 0 || line.rfind("time", 0) == 0) continue;  // header
    Waypoint w;
    if (!parse_row(line, w)) throw std::runtime_error(where() + "expected four numbers t,x,y,z");
    if (!std::isfinite(w.time) || !w.position.allFinite()) {
      throw std::runtime_error(where() + "values must be finite");
    }
    if (!points.empty() && !(w.time > points.back().time)) {
      throw std::runtime_error(where() + "time must increase");
    }
    points.push_back(w);
  }
  if (points.empty()) throw std::runtime_error(file.string() + ": no waypoints");
  return Trajectory(std::move(points));
}

}  // namespace hvss::scene
