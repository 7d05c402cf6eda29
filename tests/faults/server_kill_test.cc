// kill -9 the hvss-server while the simulated tool presses the tissue, then start a new server on
// the same domain and session (docs/RELIABILITY.md, Faults). From the client's own servo trace
// (durable records, read while it runs):
//  * the device force never exceeds the PHANToM Desktop's 7.9 N, is never NaN, and never changes
//    by more than the safety rate limit (1 N/ms, force_safety.h) from one tick to the next;
//  * once the newest feedback is 100 ms old the device force is exactly zero (the watchdog fades
//    it out over 75 ms after a 3-server-period timeout, feedback_watchdog.h) and stays zero while
//    no server answers;
//  * when the new server answers, the client reconnects by itself and ramps the force back up
//    (watchdog scale through (0, 1), not a jump), and presses again with real force.
#include "tests/faults/fault_fixture.h"
#include "tests/faults/trace_watch.h"

#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

namespace {

using namespace std::chrono_literals;
using hvss::testing::Child;
using hvss::testing::FaultTest;
using hvss::testing::read_json;
using hvss::testing::TraceWatch;

constexpr double kMaxForce = 7.9;     // N, phantom_desktop_limits()
constexpr double kMaxStep = 1.0;      // N per 1 ms tick: ForceSafety's default 1 N/ms
constexpr double kPressing = 0.1;     // N: the tool is pressing the tissue
constexpr double kFadeBoundMs = 100;  // zero within 100 ms of the last feedback

class ServerKill : public FaultTest {};

TEST_F(ServerKill, ForceFadesToZeroAndRampsUpAgainOnANewServer) {
  const auto trace_file = dir_ / "client.trace";
  auto cargs = client_args("120");
  for (const auto& a : {std::string("--repeat"), std::string("--wait-server"), std::string("60"),
                        std::string("--trace"), trace_file.string(), std::string("--summary-json"),
                        (dir_ / "client.json").string()})
    cargs.push_back(a);
  auto first_args = server_args("0");
  first_args.push_back("--summary-json");
  first_args.push_back((dir_ / "first.json").string());
  std::optional<Child> first(std::in_place, "hvss-server", first_args, dir_ / "first.log");
  Child client("hvss-client", cargs, dir_ / "client.log");
  ASSERT_TRUE(first->started() && client.started());

  TraceWatch watch(trace_file);
  // Pressing, with fresh feedback (watchdog fully open): the moment to pull the plug.
  auto force = [&](std::span<const double> r) {
    const std::size_t c = watch.col("device_x_n");
    return std::hypot(r[c], r[c + 1], r[c + 2]);
  };
  const auto pressing = watch.wait_for(
      0,
      [&](std::span<const double> r) {
        return force(r) > kPressing && r[watch.col("watchdog_scale")] == 1.0;
      },
      90s);
  ASSERT_TRUE(pressing) << "the tool never pressed the tissue\n" << client.log() << first->log();
  first->signal(SIGKILL);
  ASSERT_EQ(first->wait(5s), -SIGKILL);
  first.reset();

  // The server is gone: wait until the client has had no feedback for half a second.
  const auto lost = watch.wait_for(
      *pressing, [&](std::span<const double> r) { return r[watch.col("feedback_age_ms")] > 500; },
      20s);
  ASSERT_TRUE(lost) << client.log();

  auto second_args = server_args("0");
  second_args.push_back("--summary-json");
  second_args.push_back((dir_ / "second.json").string());
  Child second("hvss-server", second_args, dir_ / "second.log");
  ASSERT_TRUE(second.started());
  // Reconnected (watchdog open again) and pressing again on the new server's tissue.
  const auto back = watch.wait_for(
      *lost, [&](std::span<const double> r) { return r[watch.col("watchdog_scale")] == 1.0; }, 90s);
  ASSERT_TRUE(back) << "the client did not reconnect\n" << client.log() << second.log();
  const auto pressing_again = watch.wait_for(
      *back,
      [&](std::span<const double> r) {
        return force(r) > kPressing && r[watch.col("watchdog_scale")] == 1.0;
      },
      30s);
  ASSERT_TRUE(pressing_again) << "no force after the reconnect\n" << client.log();

  client.signal(SIGTERM);
  ASSERT_EQ(client.wait(10s), 0) << client.log();
  second.signal(SIGTERM);
  ASSERT_EQ(second.wait(10s), 0) << second.log();

  // The whole run, from the closed trace.
  const auto t = hvss::trace::read_trace(trace_file);
  ASSERT_FALSE(t.damage()) << t.damage()->reason;
  const auto c = [&](const char* name) { return t.column(name).value(); };
  const std::size_t dev = c("device_x_n"), age = c("feedback_age_ms"), scale = c("watchdog_scale");
  const std::size_t seq = c("feedback_seq");
  ASSERT_GT(t.rows(), *pressing_again);

  double prev_fx = 0, prev_fy = 0, prev_fz = 0, worst_step = 0, peak = 0;
  for (std::size_t i = 0; i < t.rows(); ++i) {
    const auto r = t.row(i);
    for (std::size_t k = 0; k < r.size(); ++k)
      ASSERT_TRUE(std::isfinite(r[k])) << "row " << i << " column " << t.schema().columns[k];
    const double f = std::hypot(r[dev], r[dev + 1], r[dev + 2]);
    peak = std::max(peak, f);
    EXPECT_LE(f, kMaxForce + 1e-9) << "row " << i;
    worst_step = std::max(worst_step,
                          std::hypot(r[dev] - prev_fx, r[dev + 1] - prev_fy, r[dev + 2] - prev_fz));
    prev_fx = r[dev], prev_fy = r[dev + 1], prev_fz = r[dev + 2];
  }
  EXPECT_LE(worst_step, kMaxStep + 1e-9);
  EXPECT_GT(peak, kPressing);

  // The outage: the rows after the kill whose newest feedback is old. The first one after the
  // pressing row whose age passes the watchdog's timeout starts it; it ends at the first fresh
  // row after `lost`.
  std::size_t gap_begin = *pressing;
  while (gap_begin < *lost && t.row(gap_begin)[age] < kFadeBoundMs) ++gap_begin;
  std::size_t gap_end = *lost;
  while (gap_end < t.rows() && t.row(gap_end)[scale] == 0.0) ++gap_end;
  ASSERT_LT(gap_end, t.rows());
  const double seq_before = t.row(gap_begin)[seq];
  std::size_t faded = 0;
  double oldest = 0;  // ms
  for (std::size_t i = gap_begin; i < gap_end; ++i) {
    const auto r = t.row(i);
    if (r[seq] != seq_before) break;  // the new server's first feedback
    if (r[age] < kFadeBoundMs) continue;
    ++faded;
    oldest = std::max(oldest, r[age]);
    EXPECT_EQ(r[scale], 0.0) << "row " << i << ", feedback " << r[age] << " ms old";
    EXPECT_EQ(std::hypot(r[dev], r[dev + 1], r[dev + 2]), 0.0)
        << "row " << i << ": force while the server is gone, feedback " << r[age] << " ms old";
  }
  // The outage lasted (on the servo clock: a loaded machine skips ticks, so rows undercount it).
  EXPECT_GT(faded, 0u);
  EXPECT_GT(oldest, 400.0) << "the outage was shorter than the test waited for";
  // The reconnect: the scale comes back from below one half and passes through (0, 1) over many
  // ticks before the watchdog is open again (on a loaded machine the new server's first steps
  // can be late enough for the watchdog to turn back for a while: it may dip, never jump).
  std::size_t ramp_begin = gap_end, ramp_ticks = 0;
  while (ramp_begin < t.rows() && t.row(ramp_begin)[scale] == 0.0) ++ramp_begin;
  ASSERT_LE(ramp_begin, *back);
  EXPECT_LT(t.row(ramp_begin)[scale], 0.5) << "the force came back in a jump";
  for (std::size_t i = ramp_begin; i < *back; ++i)
    if (t.row(i)[scale] > 0.0 && t.row(i)[scale] < 1.0) ++ramp_ticks;
  EXPECT_GE(ramp_ticks, 10u) << "the ramp is not a ramp";
  EXPECT_NE(t.row(*back)[seq], seq_before);

  std::printf(
      "pressing at row %zu (t %.3f s, %.3f N), outage rows %zu..%zu (%zu faded), lost at row %zu, "
      "ramp from row %zu over %zu ticks, pressing again at row %zu (t %.3f s), %zu rows, peak "
      "%.3f N, largest step %.4f N\n",
      *pressing, t.row(*pressing)[0], force(t.row(*pressing)), gap_begin, gap_end, faded, *lost,
      ramp_begin, ramp_ticks, *pressing_again, t.row(*pressing_again)[0], t.rows(), peak,
      worst_step);

  const auto second_summary = read_json(dir_ / "second.json");
  ASSERT_TRUE(second_summary.is_object()) << second.log();
  EXPECT_GT(second_summary["commands_received"].get<double>(), 100) << second_summary.dump();
  EXPECT_GT(second_summary["contact_steps"].get<double>(), 0) << second_summary.dump();
  EXPECT_EQ(second_summary["non_finite_steps"].get<int>(), 0);
  const auto cs = read_json(dir_ / "client.json");
  ASSERT_TRUE(cs.is_object()) << client.log();
  EXPECT_EQ(cs["rejected_feedback"].get<int>(), 0) << cs.dump();
  EXPECT_EQ(cs["dropped_trace_rows"].get<int>(), 0) << cs.dump();
}

}  // namespace
