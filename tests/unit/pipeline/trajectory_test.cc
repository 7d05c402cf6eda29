// Scripted tool paths: minimum-jerk segments through the waypoints, and path files that are
// rejected with file, line and reason.

#include "server/loop/trajectory.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace {

using hvss::loop::Trajectory;
using testing::HasSubstr;

TEST(Trajectory, PassesThroughWaypointsAndClamps) {
  Trajectory t({{0, {0, 0, 0}}, {1, {1, 2, 3}}, {3, {1, 2, 0}}});
  EXPECT_TRUE(t.position(0).isApprox(Eigen::Vector3d(0, 0, 0)));
  EXPECT_TRUE(t.position(1).isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_TRUE(t.position(3).isApprox(Eigen::Vector3d(1, 2, 0)));
  EXPECT_TRUE(t.position(-1).isApprox(t.position(0)));
  EXPECT_TRUE(t.position(10).isApprox(t.position(3)));
  EXPECT_TRUE(t.position(0.5).isApprox(Eigen::Vector3d(0.5, 1, 1.5)));  // symmetric blend
}

TEST(Trajectory, VelocityIsContinuousAndZeroAtWaypoints) {
  Trajectory t({{0, {0, 0, 0}}, {1, {1, 0, 0}}, {2, {0, 0, 0}}});
  const double h = 1e-6;
  for (double at : {0.0 + h, 1.0, 2.0 - h}) {
    const double v = (t.position(at + h).x() - t.position(at - h).x()) / (2 * h);
    EXPECT_NEAR(v, 0, 1e-4) << at;
  }
}

TEST(Trajectory, RejectsTimesThatDoNotIncrease) {
  EXPECT_THROW(Trajectory({{0, {0, 0, 0}}, {0, {1, 0, 0}}}), std::invalid_argument);
  EXPECT_THROW(Trajectory({}), std::invalid_argument);
}

TEST(Trajectory, PressTumourTouchesPressesStrokesAndWithdraws) {
  const Eigen::Vector3d start(0, 0, 0.05), top(0.01, 0.02, 0.02);
  const double r = 0.005;
  const auto t = hvss::loop::press_tumour(start, top, r);
  EXPECT_NEAR(t.duration(), 5.0, 1e-12);
  double lowest = 1;
  for (double s = 0; s <= t.duration(); s += 0.001) lowest = std::min(lowest, t.position(s).z());
  EXPECT_NEAR(lowest, top.z() + r - 0.005, 1e-9);  // pressed 5 mm past first touch
  EXPECT_NEAR(t.position(t.duration()).z(), start.z(), 1e-12);
}

// The soak run's repeated path: back to the start after the end, then the same motion again, with
// no jump at the seam (position and velocity continuous).
TEST(Trajectory, ClosedLoopRepeatsWithoutAJump) {
  const Trajectory path({{0, {0, 0, 0}}, {1, {0.01, 0, 0}}, {2, {0.01, 0.02, 0}}});
  const auto loop = hvss::loop::closed_loop(path, 0.5);
  EXPECT_DOUBLE_EQ(loop.duration(), 2.5);
  for (double t : {0.0, 0.3, 1.0, 1.7, 2.2}) {
    EXPECT_TRUE(hvss::loop::repeat_position(loop, t + 2.5).isApprox(loop.position(t), 1e-12)) << t;
    EXPECT_TRUE(hvss::loop::repeat_position(loop, t + 25.0).isApprox(loop.position(t), 1e-9)) << t;
  }
  const double h = 1e-6;
  for (double seam : {2.5, 5.0}) {
    const Eigen::Vector3d before = hvss::loop::repeat_position(loop, seam - h);
    const Eigen::Vector3d after = hvss::loop::repeat_position(loop, seam + h);
    EXPECT_LT((after - before).norm(), 1e-9) << seam;  // rest to rest: no step, no velocity jump
    EXPECT_LT(hvss::loop::repeat_position(loop, seam).norm(), 1e-12) << seam;
  }
  EXPECT_THROW(hvss::loop::closed_loop(path, 0), std::invalid_argument);
  EXPECT_THROW(hvss::loop::closed_loop(path, std::nan("")), std::invalid_argument);
}

class TrajectoryFile : public testing::Test {
 protected:
  std::filesystem::path write(const std::string& text) {
    path_ = std::filesystem::temp_directory_path() /
            ("hvss_path_" + std::to_string(::getpid()) + ".csv");
    std::ofstream(path_) << text;
    return path_;
  }
  void TearDown() override { std::filesystem::remove(path_); }
  std::filesystem::path path_;
};

TEST_F(TrajectoryFile, LoadsCsvWithHeaderAndComments) {
  const auto t = hvss::loop::load_trajectory(write("t,x,y,z\n# comment\n0,0,0,0\n1,0.01,0,0\n"));
  EXPECT_EQ(t.waypoints().size(), 2u);
  EXPECT_DOUBLE_EQ(t.position(1).x(), 0.01);
}

TEST_F(TrajectoryFile, BadLinesNameTheLine) {
  auto expect = [&](const std::string& text, const std::string& what) {
    try {
      hvss::loop::load_trajectory(write(text));
      FAIL() << text;
    } catch (const std::runtime_error& e) {
      EXPECT_THAT(e.what(), HasSubstr(what)) << e.what();
    }
  };
  expect("t,x,y,z\n0,0,0,0\n1,0,zero,0\n", ":3: expected four numbers");
  expect("0,0,0,0\n0,1,0,0\n", ":2: time must increase");
  expect("0,0,0,nan\n", ":1: values must be finite");
  expect("# nothing\n", "no waypoints");
}

}  // namespace
