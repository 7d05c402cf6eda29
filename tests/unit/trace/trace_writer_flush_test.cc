// The servo trace writer (client/servo/trace_writer.h) flushes on its own thread every
// kFlushPeriod: rows reach the file while the writer is still open, so a process killed at any
// moment leaves at most the last ~100 ms unwritten. Nothing here asserts a time: the test waits
// (up to a generous bound) for rows to appear on disk before close() is ever called.
#include "client/servo/trace_writer.h"
#include "common/trace/trace_reader.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

namespace {

namespace fs = std::filesystem;

hvss::servo::TraceRow row(std::uint64_t k) {
  hvss::servo::TraceRow r;
  r.time = static_cast<double>(k) * 1e-3;
  r.position = {0.001 * static_cast<double>(k), -2.0, 3.5};
  r.command_seq = k;
  r.device = {0.25, 0, -1};
  r.watchdog_scale = 0.5;
  return r;
}

class TraceWriterFlush : public testing::TestWithParam<const char*> {};
INSTANTIATE_TEST_SUITE_P(Formats, TraceWriterFlush, testing::Values("flush.trace", "flush.csv"),
                         [](const auto& info) {  // the file name: flush_trace, flush_csv
                           std::string name = info.param;
                           for (char& c : name) c = c == '.' ? '_' : c;
                           return name;
                         });

TEST_P(TraceWriterFlush, RowsReachTheFileWhileTheWriterIsOpen) {
  const auto file =
      fs::temp_directory_path() / (std::to_string(::getpid()) + "_" + std::string(GetParam()));
  hvss::servo::TraceWriter writer(file, 100);
  for (std::uint64_t k = 1; k <= 50; ++k) ASSERT_TRUE(writer.ring().try_push(row(k)));
  const bool csv = hvss::trace::is_csv_name(file);
  auto rows_on_disk = [&] {
    if (csv) {
      std::ifstream in(file);
      std::size_t lines = 0;
      for (std::string l; std::getline(in, l);) ++lines;
      return lines == 0 ? 0 : lines - 1;
    }
    hvss::trace::TraceReader r(file);
    r.read_available();
    return r.rows();
  };
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (rows_on_disk() < 50 && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_EQ(rows_on_disk(), 50u) << "the writer thread did not flush while open";
  writer.close();
  EXPECT_EQ(writer.rows_written(), 50u);
  EXPECT_TRUE(writer.error().empty()) << writer.error();
  if (!csv) {
    const auto r = hvss::trace::read_trace(file);
    ASSERT_EQ(r.columns(), hvss::servo::kTraceColumns);
    EXPECT_EQ(r.schema().columns, hvss::servo::trace_columns());
    EXPECT_EQ(r.schema().kind, "client_servo");
    const auto last = r.row(49);
    const auto expect = hvss::servo::trace_values(row(50));
    for (std::size_t c = 0; c < expect.size(); ++c) EXPECT_EQ(last[c], expect[c]) << c;
  }
  fs::remove(file);
}

}  // namespace
