#include "client/device/replay_device.h"
#include "client/device/simulated_phantom.h"
#include "client/servo/servo_loop.h"
#include "client/servo/trace_writer.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <vector>

namespace {

namespace fs = std::filesystem;
using hvss::device::ReplayDevice;

fs::path temp_file(const std::string& name) {
  return fs::temp_directory_path() / ("hvss_client_" + std::to_string(::getpid()) + "_" + name);
}

Eigen::Vector3d wiggle(double t) { return {0.02 * std::sin(3 * t), -0.01 * t, 0.005 * t * t}; }

// Both trace formats (trace_writer.h): CSV for *.csv, durable records for any other name.
class ReplayDeviceFormats : public testing::TestWithParam<const char*> {};
INSTANTIATE_TEST_SUITE_P(Trace, ReplayDeviceFormats,
                         testing::Values("trace.csv", "trace.hvsstrace"),
                         [](const auto& info) {  // the file name: trace_csv, trace_hvsstrace
                           std::string name = info.param;
                           for (char& c : name) c = c == '.' ? '_' : c;
                           return name;
                         });

TEST_P(ReplayDeviceFormats, ReadsBackATraceTheServoLoopWrote) {
  const auto file = temp_file(GetParam());
  std::vector<Eigen::Vector3d> seen;
  {
    hvss::device::SimulatedPhantom sim({}, wiggle);
    hvss::servo::ServoLoop loop(sim, {});
    std::optional<hvss::servo::TraceWriter> writer(std::in_place, file, 1500);
    for (int k = 0; k < 1000; ++k) {
      const auto& row = loop.tick(k * 1'000'000LL);
      seen.emplace_back(row.position[0], row.position[1], row.position[2]);
      ASSERT_TRUE(writer->ring().try_push(row));
    }
    writer.reset();
  }
  auto trace = hvss::device::load_replay_trace(file);
  ASSERT_EQ(trace.time.size(), 1000u);
  ReplayDevice replay(std::move(trace), 1e-3);
  for (int k = 0; k < 1000; ++k) {
    const auto s = replay.read();
    ASSERT_EQ(s.position, seen[static_cast<std::size_t>(k)]) << "tick " << k;  // bit for bit
    replay.write(Eigen::Vector3d(k, 0, 0));
  }
  EXPECT_TRUE(replay.finished());
  ASSERT_EQ(replay.recorded_forces().size(), 1000u);
  EXPECT_EQ(replay.recorded_forces()[999].force.x(), 999.0);
  EXPECT_NEAR(replay.recorded_forces()[999].time, 0.999, 1e-12);
  fs::remove(file);
}

TEST(ReplayDevice, InterpolatesACoarseTraceAndHoldsAtTheEnd) {
  hvss::device::ReplayTrace trace;
  trace.time = {0.0, 0.010};
  trace.position = {Eigen::Vector3d::Zero(), Eigen::Vector3d(0.010, 0, 0)};
  ReplayDevice replay(trace, 1e-3);
  for (int k = 0; k <= 12; ++k) {
    const auto s = replay.read();
    EXPECT_NEAR(s.position.x(), std::min(k, 10) * 1e-3, 1e-12) << k;
    if (k < 10) {
      EXPECT_NEAR(s.velocity.x(), 1.0, 1e-9);
    }
    replay.write(Eigen::Vector3d::Zero());
  }
  EXPECT_TRUE(replay.finished());
}

TEST(ReplayDevice, PlainCsvWithoutHeaderAndErrorsWithLineNumbers) {
  const auto file = temp_file("plain.csv");
  {
    std::ofstream out(file);
    out << "# t x y z\n0,0,0,0\n0.001,0.001,0,0\n";
  }
  EXPECT_EQ(hvss::device::load_replay_trace(file).time.size(), 2u);
  {
    std::ofstream out(file);
    out << "t,x,y,z\n0,0,0,0\n0.001,zero,0,0\n";
  }
  try {
    hvss::device::load_replay_trace(file);
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(":3:"), std::string::npos) << e.what();
  }
  {
    std::ofstream out(file);
    out << "0,0,0,0\n0,0,0,0\n";
  }
  EXPECT_THROW(hvss::device::load_replay_trace(file), std::runtime_error);  // time not increasing
  fs::remove(file);
  EXPECT_THROW(hvss::device::load_replay_trace(file), std::runtime_error);  // missing
}

}  // namespace
