// kill -9 the client while it writes its servo trace (durable traces, docs/RELIABILITY.md): the
// file reads back up to its last flush -- every row complete and in order, a torn last record named
// with its offset -- and is still usable: hvss-trace checks and exports it, the replay device plays
// it.
#include "tests/faults/fault_fixture.h"
#include "tests/faults/trace_watch.h"

#include "client/device/replay_device.h"
#include "common/trace/trace_reader.h"

#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdlib>

namespace {

using namespace std::chrono_literals;
using hvss::testing::Child;
using hvss::testing::FaultTest;
using hvss::testing::TraceWatch;

class ClientKill : public FaultTest {};

int run_tool(const std::string& args, const std::filesystem::path& log) {
  const std::string cmd =
      std::string(HVSS_BIN_DIR) + "/hvss-trace " + args + " > " + log.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST_F(ClientKill, TraceReadsBackToTheLastFlush) {
  const auto file = dir_ / "killed.trace";
  // No server: the local floor model, so the trace has force in it too.
  Child client(
      "hvss-client",
      {"--device", "sim", "--local-model", "floor", "--duration", "120", "--trace", file.string()},
      dir_ / "client.log");
  ASSERT_TRUE(client.started());
  TraceWatch watch(file);
  ASSERT_TRUE(watch
                  .wait_for(
                      0, [](std::span<const double>) { return true; }, 30s)
                  .has_value());
  ASSERT_TRUE(watch.wait_for(
      1500, [](std::span<const double>) { return true; }, 60s));
  client.signal(SIGKILL);
  ASSERT_EQ(client.wait(5s), -SIGKILL);

  const auto t = hvss::trace::read_trace(file);
  EXPECT_GE(t.rows(), 1500u);
  if (t.damage()) {  // killed between a write(2) of half a buffer and the rest: a torn record
    EXPECT_EQ(t.damage()->offset, t.valid_bytes());
    EXPECT_NE(t.damage()->reason.find("truncated"), std::string::npos) << t.damage()->reason;
  }
  const std::size_t ts = t.column("t_s").value();
  for (std::size_t i = 1; i < t.rows(); ++i)
    ASSERT_NEAR(t.row(i)[ts] - t.row(i - 1)[ts], 1e-3, 1e-9) << "row " << i;  // none missing

  const auto log = dir_ / "tool.log";
  const int check = run_tool("check " + file.string(), log);
  EXPECT_EQ(check, t.damage() ? 1 : 0) << hvss::testing::read_text(log);
  if (t.damage()) {
    EXPECT_NE(hvss::testing::read_text(log).find("at byte " + std::to_string(t.valid_bytes())),
              std::string::npos)
        << hvss::testing::read_text(log);
  }
  ASSERT_EQ(run_tool("csv " + file.string() + " -o " + (dir_ / "killed.csv").string(), log), 0)
      << hvss::testing::read_text(log);
  const auto replay = hvss::device::load_replay_trace(file);
  EXPECT_EQ(replay.time.size(), t.rows());
  const auto from_csv = hvss::device::load_replay_trace(dir_ / "killed.csv");
  EXPECT_EQ(from_csv.time, replay.time);
  EXPECT_EQ(from_csv.position, replay.position);
}

}  // namespace
